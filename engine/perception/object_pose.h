// The object's pose from its ArUco marker (product.md, "Objects and their pose"; the paper's AR
// markers): detect the marker in the colour image of a recording's hand-free frames, solve the
// square-marker PnP (IPPE) from the recording's intrinsics on the corners averaged over those frames,
// correct the marker's distance and tilt with a plane fitted to the registered depth inside the
// marker, and, since objects stand on the table, make O upright (z = z_W) when the marker's normal is
// within a few degrees of z_W, keeping the measured yaw. Gives X_WO = X_WC * X_CM * X_OM^-1.
//
// Frames: W (HIRO's WAIST), C (camera optical frame), M (the marker, OpenCV's convention: origin at
// the centre of the black square, x right and y up in the marker image, z out of the face),
// O (the object: origin on the table at the footprint, z up). Lengths in metres.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "core/assets.h"
#include "core/outcome.h"
#include "rgbd/recording.h"

namespace grasp::perception {

using grasp::objectAssetsDir;  // core/assets.h

/// One object's marker, from assets/objects/NAME.json (format "grasp-studio-object", field `marker`).
struct MarkerObject {
    std::string object;                                      ///< the object's name
    int marker_id = -1;                                      ///< id in DICT_4X4_50 (0..49)
    double size_m = 0.0;                                     ///< side of the black square, metres
    Eigen::Isometry3d X_OM = Eigen::Isometry3d::Identity();  ///< the marker in O
};

/// Reads every *.json in `objects_dir` ({} = objectAssetsDir()), sorted by file name. Throws
/// InputError naming the file and field when a file is not a grasp-studio-object, its marker's
/// dictionary is not DICT_4X4_50, the id is outside 0..49, size_m is not in (0, 1) m, X_OM is not a
/// pose, or two objects share an id; and when the folder is missing or holds no object.
std::vector<MarkerObject> loadMarkerCatalogue(const std::filesystem::path& objects_dir = {});

struct ObjectPoseOptions {
    int first_frame = 0;                ///< the first hand-free frame (the recording's start / the reference frame)
    int max_frames = 5;                 ///< hand-free frames used, from first_frame on
    std::string object;                 ///< only this object's marker ("" = the known marker seen in most frames)
    std::filesystem::path objects_dir;  ///< the catalogue ({} = objectAssetsDir())
    /// Frames whose corners lie further than this from the median corners (pixels) are dropped as
    /// occluded or misdetected.
    double corner_outlier_px = 1.5;
    /// Correct the marker's distance and tilt with a plane fitted to the depth inside the quad.
    bool use_depth = true;
    double depth_inner_fraction = 0.8;     ///< the part of the quad (about its centre) whose depth is used
    int min_depth_points = 60;             ///< fewer valid depth pixels: the PnP pose is kept
    double depth_max_correction_m = 0.03;  ///< a larger disagreement with PnP: depth is not trusted
    /// Make O upright (z_O = z_W) when the marker's face normal is within this angle of z_W (degrees);
    /// 0 turns it off. The object then keeps its measured yaw and marker centre.
    double upright_tolerance_deg = 8.0;
};

struct ObjectPose {
    std::string object;
    int marker_id = -1;
    Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();  ///< the object in W
    Eigen::Isometry3d X_WM = Eigen::Isometry3d::Identity();  ///< the marker in W, as measured
    int frames_used = 0;                                     ///< frames whose detection entered the average
    std::vector<int> frames;                                 ///< their indices
    double reprojection_px = 0.0;             ///< RMS distance of the final marker corners from the averaged ones
    bool depth_refined = false;               ///< the depth plane corrected distance and tilt
    int depth_points = 0;                     ///< depth pixels in the plane fit (0 when not used)
    double depth_residual_mm = 0.0;           ///< RMS distance of those points from the fitted plane, millimetres
    double depth_correction_m = 0.0;          ///< how far the depth moved the marker centre from the PnP one
    double tilt_deg = 0.0;                    ///< angle between the measured marker normal and z_W
    bool upright = false;                     ///< X_WO was made upright
    double yaw_deg = 0.0;                     ///< rotation of x_O about z_W from x_W, degrees
    std::vector<Eigen::Vector2d> corners_px;  ///< the averaged corners, OpenCV order (TL, TR, BR, BL)
};

/// One marker detection in one colour image.
struct MarkerDetection {
    int id = -1;
    std::vector<Eigen::Vector2d> corners_px;  ///< sub-pixel, OpenCV order (TL, TR, BR, BL)
};

/// Detects DICT_4X4_50 markers in a BGR (or grey) image with sub-pixel corner refinement.
std::vector<MarkerDetection> detectMarkers(const cv::Mat& image);

/// The pose of a square marker of side `size_m` from its four corners (IPPE_SQUARE), X_CM.
Eigen::Isometry3d markerPoseFromCorners(const std::vector<Eigen::Vector2d>& corners_px, double size_m,
                                        const rgbd::PinholeIntrinsics& K);

/// The object pose from frames of one static scene (the recording's hand-free frames), camera
/// `info` (intrinsics, X_WC). No pose, with the reason, when no catalogue marker is seen in any
/// frame or the marker moves between them.
Outcome<ObjectPose> estimateObjectPose(const std::vector<rgbd::RgbdFrame>& frames, const rgbd::RecordingInfo& info,
                                       const std::vector<MarkerObject>& catalogue,
                                       const ObjectPoseOptions& options = {});

/// The object pose seen in a recording's hand-free frames (options.first_frame on, at most
/// options.max_frames). No pose, with the reason naming the recording, when no known marker is
/// seen (an expected "no result"). Throws InputError for an unreadable recording or catalogue, or a
/// first_frame outside the recording.
Outcome<ObjectPose> findObjectPose(const std::filesystem::path& recording, const ObjectPoseOptions& options = {});
/// The same from an open recording (its kept frames, where it keeps them).
Outcome<ObjectPose> findObjectPose(const rgbd::RecordingReader& recording, const ObjectPoseOptions& options = {});

/// {format "grasp-studio-object-pose", version, object, marker_id, X_WO and X_WM (poseToJson),
/// yaw_deg, tilt_deg, upright, frames_used, frames, reprojection_px, depth {refined, points,
/// residual_mm, correction_m}, corners_px}.
nlohmann::json objectPoseToJson(const ObjectPose& pose);

}  // namespace grasp::perception
