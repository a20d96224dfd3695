// Frames from the camera topics on a ROS master (openni_launch, openni2_launch, freenect_launch, or
// `grasp-studio publish`). Colour and depth are paired by header stamp (stamp_pairing.h). A gap in a
// colour stream's header.seq (roscpp numbers each publisher's messages) is counted as dropped frames.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <deque>
#include <memory>

#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>

#include "capture/frame_source.h"
#include "capture/ros_images.h"
#include "capture/stamp_pairing.h"
#include "core/errors.h"
#include "core/format.h"
#include "rosgraph/ros_master.h"

namespace grasp::capture {

namespace {

// The image topics the master knows, for a message that says what is there instead.
std::string imageTopicsOnMaster() {
    ros::master::V_TopicInfo topics;
    if (!ros::master::getTopics(topics)) return "the master does not list its topics";
    std::string list;
    for (const auto& t : topics)
        if (t.datatype == "sensor_msgs/Image" || t.datatype == "sensor_msgs/CameraInfo")
            list += (list.empty() ? "" : ", ") + t.name;
    return list.empty() ? "it has no image topics" : "its image topics: " + list;
}

class RosSource : public FrameSource {
public:
    explicit RosSource(const RosSourceOptions& o) : options_(o) {
        uri_ = rosgraph::joinRosGraph(o.master_uri, 3.0);
        tolerance_s_ = o.pair_tolerance_s >= 0 ? o.pair_tolerance_s : 0.5 / o.fps;
        nh_ = std::make_unique<ros::NodeHandle>();  // after ros::init (joinRosGraph)
        nh_->setCallbackQueue(&queue_);
        // Deep queues: a disk that stalls for a few seconds loses nothing.
        const auto hints = ros::TransportHints().tcpNoDelay();
        color_sub_ = nh_->subscribe<sensor_msgs::Image>(
            o.topics.color, 300, [this](const sensor_msgs::ImageConstPtr& m) { onColor(m); }, ros::VoidConstPtr(),
            hints);
        depth_sub_ = nh_->subscribe<sensor_msgs::Image>(
            o.topics.depth, 300, [this](const sensor_msgs::ImageConstPtr& m) { depth_.push_back(m); },
            ros::VoidConstPtr(), hints);
        info_sub_ = nh_->subscribe<sensor_msgs::CameraInfo>(
            o.topics.info, 5, [this](const sensor_msgs::CameraInfoConstPtr& m) { camera_info_ = m; },
            ros::VoidConstPtr(), hints);
        const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(o.first_message_timeout_s);
        while (!camera_info_ && ros::WallTime::now() < deadline && ros::ok())
            queue_.callAvailable(ros::WallDuration(0.02));
        if (!camera_info_)
            throw UnavailableError("ros: nothing on " + o.topics.info + " at " + uri_ + " within " +
                                   formatFigure(o.first_message_timeout_s, "%.0f") + " s; " + imageTopicsOnMaster());
        const sensor_msgs::CameraInfo& k = *camera_info_;
        rgbd::RecordingInfo& info = info_.recording;
        info.intrinsics = intrinsicsFrom(k);
        info.fps = o.fps;
        info.camera_pose_known = false;
        info.source = "ros:" + uri_ + o.topics.color;
        requireFittingIntrinsics(info.intrinsics, "ros: " + o.topics.info);
        last_message_ = ros::WallTime::now();
    }
    ~RosSource() override {
        color_sub_.shutdown();
        depth_sub_.shutdown();
        info_sub_.shutdown();
    }
    const SourceInfo& info() const override { return info_; }
    SourceStats stats() const override { return stats_; }

    std::optional<TimedFrame> next() override {
        while (ros::ok()) {
            if (std::optional<TimedFrame> f = pairFront()) return f;
            const size_t before = color_.size() + depth_.size();
            queue_.callAvailable(ros::WallDuration(0.01));
            if (color_.size() + depth_.size() != before) last_message_ = ros::WallTime::now();
            const double silence = (ros::WallTime::now() - last_message_).toSec();
            const double limit = stats_.delivered == 0 ? options_.first_message_timeout_s
                                                       : options_.end_after_silence_s;
            if (silence > limit) break;
        }
        // The stream has ended: what waits without a partner never gets one.
        stats_.unpaired += static_cast<int>(color_.size() + depth_.size());
        color_.clear();
        depth_.clear();
        return std::nullopt;
    }

private:
    void onColor(const sensor_msgs::ImageConstPtr& m) {
        if (last_color_seq_ >= 0 && m->header.seq > static_cast<std::uint32_t>(last_color_seq_) + 1)
            stats_.dropped += static_cast<int>(m->header.seq - static_cast<std::uint32_t>(last_color_seq_) - 1);
        last_color_seq_ = m->header.seq;
        color_.push_back(m);
    }

    std::optional<TimedFrame> pairFront() {
        auto stamp = [](const sensor_msgs::ImageConstPtr& m) { return m->header.stamp.toSec(); };
        auto pair = capture::pairFront(color_, depth_, tolerance_s_, stamp, stats_.unpaired);
        if (!pair) return std::nullopt;
        TimedFrame f;
        f.time_s = stamp(pair->first);
        f.frame.index = stats_.delivered;
        f.frame.color = colorFromImage(*pair->first, "ros: " + options_.topics.color);
        f.frame.depth_mm = depthFromImage(*pair->second, "ros: " + options_.topics.depth);
        requireSameSize(f.frame.color, f.frame.depth_mm, "ros: frame " + std::to_string(stats_.delivered),
                        options_.topics.color, options_.topics.depth);
        ++stats_.delivered;
        return f;
    }

    RosSourceOptions options_;
    std::string uri_;
    double tolerance_s_ = 0.0;
    ros::CallbackQueue queue_;
    std::unique_ptr<ros::NodeHandle> nh_;
    ros::Subscriber color_sub_, depth_sub_, info_sub_;
    sensor_msgs::CameraInfoConstPtr camera_info_;
    std::deque<sensor_msgs::ImageConstPtr> color_, depth_;
    long long last_color_seq_ = -1;
    ros::WallTime last_message_;
    SourceInfo info_;
    SourceStats stats_;
};

}  // namespace

std::unique_ptr<FrameSource> openRosSource(const RosSourceOptions& options) {
    return std::make_unique<RosSource>(options);
}

}  // namespace grasp::capture
