// Frames from the camera topics on a ROS master (openni_launch, openni2_launch, freenect_launch, or
// `grasp-studio publish`). Colour and depth are paired by header stamp (stamp_pairing.h). A gap in a
// colour stream's header.seq (roscpp numbers each publisher's messages) is counted as dropped frames.
// Where HIRO publishes its neck on /joint_states, X_WC is the head camera's pose (robot/head_camera.h).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <deque>
#include <memory>

#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>

#include "capture/frame_source.h"
#include "capture/ros_images.h"
#include "capture/stamp_pairing.h"
#include "core/errors.h"
#include "core/format.h"
#include "robot/head_camera.h"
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

// HIRO's chest and neck in a joint state: nullopt unless both neck joints are in it (an arm
// controller's state names only its arm). CHEST_JOINT0 is 0 where it is not named.
struct NeckState {
    double chest = 0.0;
    robot::HeadJoints head;
};
std::optional<NeckState> neckState(const sensor_msgs::JointState& m) {
    NeckState s;
    int found = 0;
    for (size_t i = 0; i < m.name.size() && i < m.position.size(); ++i) {
        if (m.name[i] == "CHEST_JOINT0") s.chest = m.position[i];
        if (m.name[i] == "HEAD_JOINT0") s.head.yaw_rad = m.position[i], ++found;
        if (m.name[i] == "HEAD_JOINT1") s.head.pitch_rad = m.position[i], ++found;
    }
    if (found < 2) return std::nullopt;
    return s;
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
        joints_sub_ = nh_->subscribe<sensor_msgs::JointState>(
            o.topics.joint_states, 50, [this](const sensor_msgs::JointStateConstPtr& m) { onJoints(*m); },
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
        const ros::WallTime joints_deadline = ros::WallTime::now() + ros::WallDuration(o.joint_states_wait_s);
        while (!neck_ && ros::WallTime::now() < joints_deadline && ros::ok())
            queue_.callAvailable(ros::WallDuration(0.02));
        if (neck_) {
            info.X_WC = X_WC_;
            info.camera_pose_known = true;
            info_.camera_pose_from = o.topics.joint_states + ": HEAD_JOINT0 " +
                                     formatFigure(neck_->head.yaw_rad, "%.4f") + ", HEAD_JOINT1 " +
                                     formatFigure(neck_->head.pitch_rad, "%.4f") + " rad";
        }
        last_message_ = ros::WallTime::now();
    }
    ~RosSource() override {
        color_sub_.shutdown();
        depth_sub_.shutdown();
        info_sub_.shutdown();
        joints_sub_.shutdown();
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
    // The first neck state gives X_WC; later ones only measure how far the camera turned since.
    void onJoints(const sensor_msgs::JointState& m) {
        const std::optional<NeckState> s = neckState(m);
        if (!s) return;
        // A real robot's encoders jitter: the model is loaded again only for a chest that really turned.
        if (!model_ || std::abs(model_->options().chest_rad - s->chest) > 1e-4) {
            robot::HiroModelOptions options;
            options.chest_rad = s->chest;
            model_ = robot::HiroModel::load(options);
        }
        Eigen::Isometry3d X_WC;
        try {
            X_WC = robot::headCameraPose(*model_, s->head, options_.mount);
        } catch (const InputError& e) {
            throw InputError("ros: " + options_.topics.joint_states + ": " + e.what());
        }
        if (!neck_) {
            neck_ = s;
            X_WC_ = X_WC;
            return;
        }
        const double turned_deg = Eigen::AngleAxisd(X_WC.linear() * X_WC_.linear().transpose()).angle() * 180 / M_PI;
        stats_.head_moved_deg = std::max(stats_.head_moved_deg, turned_deg);
    }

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
    ros::Subscriber color_sub_, depth_sub_, info_sub_, joints_sub_;
    std::optional<robot::HiroModel> model_;
    std::optional<NeckState> neck_;
    Eigen::Isometry3d X_WC_ = Eigen::Isometry3d::Identity();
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
