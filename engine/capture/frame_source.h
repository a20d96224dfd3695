// Where RGB-D frames come from: a sensor streaming live, or a recording made elsewhere read as a
// stream (the importers). Every source gives registered frames (depth in the colour image's pixels,
// millimetres, 0 = no reading) with their time, and says what it knows of the camera. No GL, no GUI.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include <Eigen/Geometry>

#include "rgbd/recording.h"
#include "robot/head_camera.h"

namespace grasp::capture {

/// A frame and when it was taken, seconds on the source's clock (its first frame need not be 0).
struct TimedFrame {
    rgbd::RgbdFrame frame;
    double time_s = 0.0;
};

/// What a source knows before its first frame. recording.X_WC is meaningful only where
/// recording.camera_pose_known (a sensor or an importer has no way to know where the camera is in W).
struct SourceInfo {
    rgbd::RecordingInfo recording;
    int frame_count = -1;  ///< frames in the stream; -1 for a live sensor
    /// Where recording.X_WC came from when the source knows it ("/joint_states: HEAD_JOINT0 ..."), or "".
    std::string camera_pose_from;
};

/// What a source could not deliver, counted, never hidden.
struct SourceStats {
    int delivered = 0;
    int dropped = 0;   ///< frames the sensor sent that were lost (a queue overflow, a gap in sequence numbers)
    int unpaired = 0;  ///< colour or depth images with no partner within the pairing tolerance
    /// ros: how far the camera turned on the neck after X_WC was taken from /joint_states (degrees);
    /// a recording keeps one X_WC, so a neck that moves spoils it.
    double head_moved_deg = 0.0;
};

class FrameSource {
public:
    virtual ~FrameSource() = default;
    virtual const SourceInfo& info() const = 0;
    /// The next frame, its index the count delivered so far; nullopt at the end of the stream.
    /// Throws InputError naming the file or message that was wrong.
    virtual std::optional<TimedFrame> next() = 0;
    virtual SourceStats stats() const = 0;
};

/// Camera intrinsics given on the command line: "fx,fy,cx,cy" (the size comes from the images).
struct GivenIntrinsics {
    double fx = 525.0, fy = 525.0, cx = 319.5, cy = 239.5;  ///< TUM RGB-D's defaults
    bool given = false;
};
GivenIntrinsics parseIntrinsics(const std::string& text, const std::string& what);

/// Throws InputError, naming `where`, when the principal point lies outside the images (given
/// intrinsics of another camera or resolution).
void requireFittingIntrinsics(const rgbd::PinholeIntrinsics& k, const std::string& where);

/// A camera pose X_WC given on the command line: "x,y,z,qw,qx,qy,qz" (metres; a unit quaternion,
/// normalised here). Throws InputError naming `what`.
Eigen::Isometry3d parseCameraPose(const std::string& text, const std::string& what);

/// One of our recording folders played as a stream: at its frame rate when `paced` (a demo, the
/// Record panel), as fast as it reads otherwise.
std::unique_ptr<FrameSource> openReplay(const std::filesystem::path& recording, bool paced);

/// A TUM RGB-D folder (rgb.txt, depth.txt, 16-bit depth at 5000 per metre): colour and depth paired
/// by nearest timestamp within `max_pair_gap_s` (TUM's associate.py uses 0.02 s), each image used
/// once. The frame rate is the median colour interval.
std::unique_ptr<FrameSource> openTumFolder(const std::filesystem::path& dir, const GivenIntrinsics& intrinsics,
                                           double max_pair_gap_s = 0.02);

/// A folder of organised XYZRGB(A) PCD clouds, one per frame in name order, in the camera's optical
/// frame in metres. Depth is z in millimetres; the intrinsics are fitted to the points (an organised
/// cloud is a pinhole back-projection) unless given. Times come from PCL's grabber names
/// (frame_YYYYMMDDTHHMMSS.ffffff.pcd), else frames are 1/fallback_fps apart.
std::unique_ptr<FrameSource> openPcdSequence(const std::filesystem::path& dir, const GivenIntrinsics& intrinsics,
                                             double fallback_fps = 30.0);

/// The camera topics of openni_launch, openni2_launch and freenect_launch (names configurable).
struct RosTopics {
    std::string color = "/camera/rgb/image_rect_color";        ///< sensor_msgs/Image: bgr8, rgb8 or mono8
    std::string depth = "/camera/depth_registered/image_raw";  ///< sensor_msgs/Image: 16UC1 mm or 32FC1 m
    std::string info = "/camera/rgb/camera_info";              ///< sensor_msgs/CameraInfo: the intrinsics
    std::string joint_states = "/joint_states";                ///< sensor_msgs/JointState: HIRO's neck, for X_WC
};
/// "COLOR,DEPTH,INFO[,JOINTS]" (an empty name keeps the default). Throws InputError naming `what`.
RosTopics parseRosTopics(const std::string& text, const std::string& what);

struct RosSourceOptions {
    std::string master_uri;  ///< empty: $ROS_MASTER_URI
    RosTopics topics;
    double fps = 30.0;  ///< the sensor's rate, written into recording.json
    /// Colour and depth pair when their stamps are this close; negative: half a frame (1 / (2 fps)).
    double pair_tolerance_s = -1.0;
    double first_message_timeout_s = 10.0;  ///< camera_info and the first images must come within this
    double end_after_silence_s = 2.0;       ///< the stream has ended when nothing came for this long
    /// After camera_info, wait this long for HIRO's neck on topics.joint_states (HEAD_JOINT0 and
    /// HEAD_JOINT1, CHEST_JOINT0 where given); where it comes, X_WC is the head camera's pose.
    double joint_states_wait_s = 1.0;
    robot::CameraMount mount;  ///< where the camera sits on the head
};

/// Subscribes to the camera topics on the ROS master. Throws UnavailableError when the master does
/// not answer or no camera_info arrives in time, listing the image topics the master knows.
std::unique_ptr<FrameSource> openRosSource(const RosSourceOptions& options);

/// A Kinect v1 through libfreenect (device `index`), or fakenect's playback of a dump where
/// FAKENECT_PATH is set. Throws UnavailableError when there is no Kinect.
std::unique_ptr<FrameSource> openFreenect(int index = 0);

/// An OpenNI2 device (empty `uri`: the first one) or an .oni file. Throws UnavailableError naming the
/// drivers OpenNI2 loaded when there is no device.
std::unique_ptr<FrameSource> openOpenNi2(const std::string& uri, bool paced);

/// The topics to read from a bag; empty ones are found by type and name.
struct BagTopics {
    std::string color, depth, info;
};
/// "COLOR,DEPTH,INFO" (an empty name is found in the bag).
BagTopics parseBagTopics(const std::string& text, const std::string& what);

/// A ROS1 bag: sensor_msgs/Image colour and depth, CompressedImage colour (jpeg, png) and 16UC1
/// compressedDepth, CameraInfo for the intrinsics (or `intrinsics` where given). Colour and depth
/// pair by stamp within `pair_tolerance_s` (negative: half the median colour interval).
std::unique_ptr<FrameSource> openBag(const std::filesystem::path& file, const BagTopics& topics,
                                     const GivenIntrinsics& intrinsics, double pair_tolerance_s = -1.0);

/// A source named as on the command line: ros, freenect[:N], openni2[:URI], replay:REC, tum:DIR,
/// pcd:DIR, a .bag or .oni file, or a folder
/// whose contents tell (recording.json, rgb.txt + depth.txt, *.pcd). Throws InputError listing the kinds when it
/// is none of them.
std::unique_ptr<FrameSource> openFrameSource(const std::string& spec, const GivenIntrinsics& intrinsics, bool paced);

}  // namespace grasp::capture
