#include "capture/ros_publish.h"

#include <algorithm>
#include <cstring>

#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>

#include <opencv2/imgproc.hpp>

#include "core/errors.h"
#include "core/format.h"
#include "robot/head_camera.h"
#include "rosgraph/ros_master.h"

namespace grasp::capture {

namespace {

sensor_msgs::Image imageMessage(const cv::Mat& image, const std::string& encoding, const std_msgs::Header& header) {
    sensor_msgs::Image m;
    m.header = header;
    m.width = static_cast<std::uint32_t>(image.cols);
    m.height = static_cast<std::uint32_t>(image.rows);
    m.encoding = encoding;
    m.is_bigendian = 0;
    m.step = static_cast<std::uint32_t>(image.cols * image.elemSize());
    m.data.resize(size_t(m.step) * m.height);
    for (int y = 0; y < image.rows; ++y) std::memcpy(&m.data[size_t(y) * m.step], image.ptr(y), m.step);
    return m;
}

sensor_msgs::CameraInfo cameraInfo(const rgbd::PinholeIntrinsics& k, const std_msgs::Header& header) {
    sensor_msgs::CameraInfo info;
    info.header = header;
    info.width = static_cast<std::uint32_t>(k.width);
    info.height = static_cast<std::uint32_t>(k.height);
    info.distortion_model = "plumb_bob";
    info.D = {0, 0, 0, 0, 0};  // our frames are rectified
    info.K = {k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1};
    info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    info.P = {k.fx, 0, k.cx, 0, 0, k.fy, k.cy, 0, 0, 0, 1, 0};
    return info;
}

// HIRO's chest and neck holding the camera at the recording's X_WC, or why no neck pose does.
Outcome<robot::HeadJoints> neckForRecording(const rgbd::RecordingInfo& info, const robot::CameraMount& mount) {
    if (!info.camera_pose_known) return Outcome<robot::HeadJoints>::none("the recording's X_WC is not known");
    return robot::headJointsForCamera(robot::HiroModel::load(), info.X_WC, mount);
}

}  // namespace

PublishReport publishRecording(const rgbd::RecordingReader& recording, const PublishOptions& o,
                               const rgbd::ProgressFn& progress) {
    if (!(o.rate > 0)) throw InputError("publish: the rate must be positive");
    PublishReport report;
    report.master_uri = rosgraph::joinRosGraph(o.master_uri, 3.0);
    ros::NodeHandle nh;
    // Deep queues: a subscriber that falls behind for a few seconds still gets every frame.
    ros::Publisher color = nh.advertise<sensor_msgs::Image>(o.topics.color, 300);
    ros::Publisher depth = nh.advertise<sensor_msgs::Image>(o.topics.depth, 300);
    ros::Publisher info = nh.advertise<sensor_msgs::CameraInfo>(o.topics.info, 300);
    const Outcome<robot::HeadJoints> neck = neckForRecording(recording.info(), o.mount);
    ros::Publisher joints;
    sensor_msgs::JointState neck_state;
    if (neck) {
        joints = nh.advertise<sensor_msgs::JointState>(o.topics.joint_states, 300);
        neck_state.name = {"CHEST_JOINT0", "HEAD_JOINT0", "HEAD_JOINT1"};
        neck_state.position = {0.0, neck->yaw_rad, neck->pitch_rad};
        report.head = "HEAD_JOINT0 " + formatFigure(neck->yaw_rad, "%.4f") + ", HEAD_JOINT1 " +
                      formatFigure(neck->pitch_rad, "%.4f") + " rad on " + o.topics.joint_states;
    } else {
        report.head = "no " + o.topics.joint_states + ": " + neck.reason();
    }
    if (o.wait_for_subscribers_s > 0) {
        const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(o.wait_for_subscribers_s);
        while (color.getNumSubscribers() == 0 || depth.getNumSubscribers() == 0 || info.getNumSubscribers() == 0) {
            if (ros::WallTime::now() > deadline || !ros::ok())
                throw UnavailableError("publish: no subscriber on " + o.topics.color + ", " + o.topics.depth + " and " +
                                       o.topics.info + " at " + report.master_uri + " within " +
                                       formatFigure(o.wait_for_subscribers_s, "%.0f") + " s; nothing was sent");
            ros::WallDuration(0.02).sleep();
        }
    }
    report.subscribers = static_cast<int>(color.getNumSubscribers());
    const rgbd::RecordingInfo& k = recording.info();
    const double period_s = 1.0 / (k.fps * o.rate);
    const ros::WallTime start = ros::WallTime::now();
    const ros::Time stamp0 = ros::Time::now();
    std_msgs::Header header;
    header.frame_id = "camera_rgb_optical_frame";
    const int total = recording.frameCount() * std::max(1, o.repeat);
    for (int i = 0; i < total && ros::ok(); ++i) {
        const rgbd::RgbdFrame f = recording.readFrame(i % recording.frameCount());
        // The recording's own clock in the stamps, the wall clock paces the sending.
        header.stamp = stamp0 + ros::Duration(i / k.fps);
        cv::Mat rgb;
        cv::cvtColor(f.color, rgb, cv::COLOR_BGR2RGB);
        const ros::WallDuration wait = start + ros::WallDuration(i * period_s) - ros::WallTime::now();
        if (wait > ros::WallDuration(0)) wait.sleep();
        if (neck) {
            neck_state.header.stamp = header.stamp;
            joints.publish(neck_state);
        }
        info.publish(cameraInfo(k.intrinsics, header));
        depth.publish(imageMessage(f.depth_mm, "16UC1", header));
        color.publish(imageMessage(rgb, "rgb8", header));
        ++report.frames;
        if (progress && !progress(report.frames, total)) break;
    }
    ros::WallDuration(o.linger_s).sleep();
    return report;
}

}  // namespace grasp::capture
