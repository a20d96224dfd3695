// Synthetic demonstrations: the virtual Kinect on HIRO's head watches a hand reach for one of the
// paper's objects and grasp it. Frames 0..k show the object alone; then the hand enters, moves along
// its type's approach group with a minimum-jerk profile, a little curvature and tremor, pre-shapes
// during the approach, closes on the grasp region and rests there. truth.json is computed from the
// rendered scene, not restated from the inputs.
#pragma once

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "core/assets.h"
#include "rgbd/recording.h"
#include "handpose/hand_model.h"
#include "handpose/pre_grasp_pose.h"
#include "synth/kinect_model.h"
#include "synth/objects.h"

namespace grasp::synth {

/// The scene around the object, in W (metres).
struct TableScene {
    double table_top_z = -0.12;                    ///< table top height in W
    Eigen::Vector3d table_center{0.55, 0.0, 0.0};  ///< x, y of the slab's centre
    Eigen::Vector3d table_size{0.90, 1.30, 0.04};
    Eigen::Vector3f table_color{0.80f, 0.64f, 0.45f};  ///< light wood, the hard case for skin rules
    Eigen::Vector3f background{0.50f, 0.52f, 0.55f};
};

struct DemoOptions {
    std::string object = "mug";
    int human_type = 4;
    std::uint64_t seed = 1;
    /// The object's pose on the table: x, y (metres, W) and yaw (degrees about z_W).
    Eigen::Vector3d object_pose{0.36, 0.0, 0.0};
    int frames = 90;
    double fps = 30.0;
    int object_only_frames = 10;  ///< frames 0..k-1 show no hand
    double variation = 1.0;       ///< 0 = the nominal hand and path, 1 = the full variation
    bool noise = true;            ///< Kinect depth and colour noise
    bool left_hand = false;
    bool with_hand = true;  ///< false: the object alone on the table (a scene for reproduction)
    HeadCamera camera;
    TableScene scene;
    /// Calibration markers lying in the scene (perception/camera_calibration.h's boards), their
    /// X_OM read as the pose in W; drawn with the table's label, as a printed sheet is part of it.
    std::vector<MarkerSpec> board;
};

/// One frame of a demonstration, for seeding the hand-pose database: the sensor's images, the true
/// skin mask (from the label pass) and the true centroid of the visible skin.
struct HandView {
    int frame = 0;
    int approach_end_frame = 0;
    cv::Mat color;       ///< CV_8UC3, with the demonstration's noise
    cv::Mat depth_mm;    ///< CV_16UC1
    cv::Mat skin_truth;  ///< CV_8UC1, 255 where the camera sees skin
    Eigen::Vector3d hand_centroid_W = Eigen::Vector3d::Zero();
    rgbd::PinholeIntrinsics intrinsics;
    Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
};

/// One frame as the sensor sees it with the exact surface behind each pixel (for tests of the
/// table's segmentation): the noisy depth and the true table and object masks.
struct SceneView {
    cv::Mat depth_mm;      ///< CV_16UC1, with the demonstration's noise
    cv::Mat table_truth;   ///< CV_8UC1, 255 where the camera sees the table
    cv::Mat object_truth;  ///< CV_8UC1, 255 where it sees the object
    cv::Mat marker_truth;  ///< CV_8UC1, 255 where it sees the object's marker board (flat on the table)
    rgbd::PinholeIntrinsics intrinsics;
    Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
};

/// A demonstration rendered one frame at a time, so that a window can show its progress between
/// frames. Needs a current GL context for its whole life. The recording appears under `out` only
/// once finish() has run; a job destroyed before that leaves nothing behind.
class DemonstrationJob {
public:
    /// Plans the grasp and sets up the scene. Throws InputError for an unknown object, a type the
    /// paper did not demonstrate on it, or a bad option. With an empty `out` the job writes nothing
    /// and only renders views (handView).
    DemonstrationJob(const DemoOptions& options, const std::filesystem::path& out);
    ~DemonstrationJob();
    DemonstrationJob(const DemonstrationJob&) = delete;
    DemonstrationJob& operator=(const DemonstrationJob&) = delete;

    int frameCount() const;
    int framesDone() const;
    bool done() const;
    /// Renders, adds noise to and queues the next frame.
    void step();
    /// Renders what is left, computes the truth, writes truth.json and commits the recording.
    nlohmann::json finish();
    /// Renders the frame `frames_before_approach_end` before the approach ends, as the sensor sees
    /// it, without writing anything. Throws InputError when the hand never reaches the object.
    HandView handView(int frames_before_approach_end);
    /// Renders frame `frame` with its true table and object masks, without writing anything.
    SceneView sceneView(int frame);

    struct State;

private:
    std::unique_ptr<State> s_;
};

/// Where on the table the operator demonstrates a grasp of this human type (object x, y in W,
/// metres). From above, the hand must stay beyond the Kinect's 0.5 m minimum range of HIRO's head
/// camera, some 0.67 m above the table top: near the robot (x 0.36) it would be nearer than that
/// through most of the approach, so grasps from above are shown further out, across the table
/// where the operator stands. The robot reproduces them wherever the object is moved to.
struct TableArea {
    double x_min, x_max, y_min, y_max;
    double x_mid() const { return 0.5 * (x_min + x_max); }
};
/// Throws InputError for a type outside 1..9.
TableArea demonstrationArea(int human_type);

/// Renders the demonstration into the recording folder `out` (written atomically, with truth.json)
/// and returns the truth. Without a hand, truth.json holds the object, its pose and its marker only. Needs a current GL context. Throws InputError for an unknown object, a
/// type the paper did not demonstrate on it, or a bad option.
nlohmann::json generateDemonstration(const DemoOptions& options, const std::filesystem::path& out,
                                     const rgbd::ProgressFn& progress = {});

/// The posed hand of a demonstration's final grasp (for tests and contact sheets): placed at the
/// object's grasp region, fingers closed on its surface. Also returns the worst interpenetration
/// (metres, > 0 means inside the object).
struct FinalGrasp {
    handpose::HandShape shape;
    handpose::HandPose pre_shape;
    handpose::HandPose final_pose;
    double max_interpenetration_m = 0.0;
};
FinalGrasp planFinalGrasp(const ObjectModel& object, const Eigen::Isometry3d& X_WO, int human_type,
                          const handpose::HandShape& shape, std::uint64_t seed, double variation);

/// The object pose of a demonstration: X_WO = translation(x, y, table top) * Rz(yaw).
Eigen::Isometry3d objectPoseW(const Eigen::Vector3d& pose_xy_yaw_deg, const TableScene& scene);

/// Reads DemoOptions from a JSON object (fields: object, grasp, seed, object_pose [x, y, yaw_deg],
/// frames, variation, noise, left_hand, with_hand); errors name `file` and `where`.
DemoOptions demoOptionsFromJson(const nlohmann::json& j, const std::string& file, const std::string& where);

using grasp::objectAssetsDir;  // core/assets.h: where object meshes are loaded from

}  // namespace grasp::synth
