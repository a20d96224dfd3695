// Frames from the camera topics on a ROS master (openni_launch, openni2_launch, freenect_launch, or
// `grasp-studio publish`). Colour and depth are paired by header stamp: the two at the front of their
// queues pair when within the tolerance, else the older one is counted unpaired. A gap in a colour
// stream's header.seq (roscpp numbers each publisher's messages) is counted as dropped frames.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <deque>
#include <memory>

#include <opencv2/imgproc.hpp>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>

#include "capture/frame_source.h"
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

cv::Mat colorImage(const sensor_msgs::Image& m, const std::string& topic) {
    const int w = static_cast<int>(m.width), h = static_cast<int>(m.height);
    const size_t channels = m.encoding == "mono8" ? 1 : 3;
    if (m.encoding != "bgr8" && m.encoding != "rgb8" && m.encoding != "mono8")
        throw InputError("ros: " + topic + " sends encoding '" + m.encoding + "'; colour must be bgr8, rgb8 or mono8");
    if (m.step < m.width * channels || m.data.size() < size_t(m.step) * m.height)
        throw InputError("ros: " + topic + " sent an image of " + std::to_string(m.data.size()) + " bytes for " +
                         std::to_string(w) + "x" + std::to_string(h) + " " + m.encoding);
    const cv::Mat wrapped(h, w, channels == 1 ? CV_8UC1 : CV_8UC3, const_cast<std::uint8_t*>(m.data.data()), m.step);
    cv::Mat bgr;
    if (m.encoding == "rgb8") cv::cvtColor(wrapped, bgr, cv::COLOR_RGB2BGR);
    else if (m.encoding == "mono8") cv::cvtColor(wrapped, bgr, cv::COLOR_GRAY2BGR);
    else bgr = wrapped.clone();
    return bgr;
}

cv::Mat depthImageMm(const sensor_msgs::Image& m, const std::string& topic) {
    const int w = static_cast<int>(m.width), h = static_cast<int>(m.height);
    const bool mm = m.encoding == "16UC1" || m.encoding == "mono16", metres = m.encoding == "32FC1";
    if (!mm && !metres)
        throw InputError("ros: " + topic + " sends encoding '" + m.encoding +
                         "'; depth must be 16UC1 (millimetres) or 32FC1 (metres)");
    const size_t bytes = mm ? 2 : 4;
    if (m.is_bigendian) throw InputError("ros: " + topic + " sends big-endian depth, which this build does not read");
    if (m.step < m.width * bytes || m.data.size() < size_t(m.step) * m.height)
        throw InputError("ros: " + topic + " sent a depth image of " + std::to_string(m.data.size()) + " bytes for " +
                         std::to_string(w) + "x" + std::to_string(h) + " " + m.encoding);
    const cv::Mat wrapped(h, w, mm ? CV_16UC1 : CV_32FC1, const_cast<std::uint8_t*>(m.data.data()), m.step);
    if (mm) return wrapped.clone();
    cv::Mat out(h, w, CV_16UC1, cv::Scalar(0));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float z = wrapped.at<float>(y, x);  // NaN or 0: no reading
            if (std::isfinite(z) && z > 0 && z < 65.535f)
                out.at<std::uint16_t>(y, x) = static_cast<std::uint16_t>(std::lround(z * 1000.0f));
        }
    return out;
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
        info.intrinsics = {static_cast<int>(k.width), static_cast<int>(k.height), k.K[0], k.K[4], k.K[2], k.K[5]};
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
        while (!color_.empty() && !depth_.empty()) {
            const double tc = color_.front()->header.stamp.toSec(), td = depth_.front()->header.stamp.toSec();
            if (std::abs(tc - td) <= tolerance_s_) {
                TimedFrame f;
                f.time_s = tc;
                f.frame.index = stats_.delivered;
                f.frame.color = colorImage(*color_.front(), options_.topics.color);
                f.frame.depth_mm = depthImageMm(*depth_.front(), options_.topics.depth);
                if (f.frame.color.size() != f.frame.depth_mm.size())
                    throw InputError(
                        "ros: colour on " + options_.topics.color + " is " + std::to_string(f.frame.color.cols) + "x" +
                        std::to_string(f.frame.color.rows) + ", depth on " + options_.topics.depth + " " +
                        std::to_string(f.frame.depth_mm.cols) + "x" + std::to_string(f.frame.depth_mm.rows) +
                        ": the depth must be registered to the colour image (depth_registered)");
                color_.pop_front();
                depth_.pop_front();
                ++stats_.delivered;
                return f;
            }
            // The older of the two has no partner: later ones are further from it.
            if (tc < td) color_.pop_front();
            else depth_.pop_front();
            ++stats_.unpaired;
        }
        return std::nullopt;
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
