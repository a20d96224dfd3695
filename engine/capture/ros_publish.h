// One of our recordings played as the camera topics openni_launch publishes, on a ROS master: colour
// (rgb8, as openni's image_rect_color), registered depth (16UC1 millimetres) and camera_info, each
// frame's three messages with one stamp. A lab tries the whole chain without the robot, and the
// tests exercise the real ROS path with it.
#pragma once

#include "capture/frame_source.h"
#include "rgbd/recording.h"

namespace grasp::capture {

struct PublishOptions {
    std::string master_uri;  ///< empty: $ROS_MASTER_URI
    RosTopics topics;
    double rate = 1.0;  ///< playback speed: 1 plays at the recording's frame rate
    /// Before the first frame, wait up to this long until each topic has a subscriber (0: start at once).
    double wait_for_subscribers_s = 0.0;
    double linger_s = 1.0;  ///< stays up this long after the last frame, so it is delivered
    int repeat = 1;         ///< plays the recording this many times, the stamps running on (a long stream)
    /// HIRO's neck on topics.joint_states (CHEST_JOINT0, HEAD_JOINT0, HEAD_JOINT1) at each frame, the
    /// joints that put the camera at the recording's X_WC through this mount; none where no neck pose does.
    robot::CameraMount mount;
};

struct PublishReport {
    std::string master_uri;
    int frames = 0;
    int subscribers = 0;  ///< on the colour topic when the first frame went out
    /// "HEAD_JOINT0 0.0000, HEAD_JOINT1 1.2000 rad on /joint_states", or why no neck was published.
    std::string head;
};

/// Publishes every frame of `recording`. Progress is (frames, total); returning false stops. Throws
/// UnavailableError for a master that does not answer, or no subscriber within the wait.
PublishReport publishRecording(const rgbd::RecordingReader& recording, const PublishOptions& options,
                               const rgbd::ProgressFn& progress = {});

}  // namespace grasp::capture
