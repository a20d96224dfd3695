// Mapping (paper IV.A): from what the sensor saw of a demonstration (the hand's centroid track of
// the approach stage, the box of the contact candidates, the recognised type) to the gripper's
// grasp: approach frame, target frame, contact points C1, C2 and width W.
//
// Gripper frame G (product.md): x = approach direction (towards the object), y = closing axis (the
// axis C1 -> C2), z = x cross y. The approach frame A and the target frame T are gripper frames; T
// has A's orientation.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "core/outcome.h"
#include "grasp/table_one.h"

namespace grasp::grasping {

/// One hand centroid of the track: frame index and p_WH (metres, W).
struct TrackPoint {
    int frame = 0;
    Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
};

/// What mapping needs from an observation (observation.json, or a synthetic truth.json through
/// mappingInputFromTruth).
struct MappingInput {
    std::string source;               ///< the file it came from, for messages
    std::vector<TrackPoint> track_W;  ///< hand centroids in frame order (any frames; see approach_end_frame)
    int approach_end_frame = -1;      ///< last frame of the approach stage; -1: use the whole track
    /// The frames the line is fitted to, where the observation chose them (its reliable frames);
    /// empty: every track point up to approach_end_frame.
    std::vector<int> line_frames;
    /// The observation found too few reliable frames in the approach stage for a line (see
    /// perception's Observation::approach_track_unreliable).
    bool track_unreliable = false;
    int human_type = 0;     ///< the recognised human pre-grasp type, 1..9
    Extremes candidates_W;  ///< axis-aligned box of the contact candidates, metres, W
    /// The candidates themselves, when known (oriented mode then takes their extremes in A; without
    /// them it takes the extremes of the box's eight corners).
    std::vector<Eigen::Vector3d> candidate_points_W;
    std::optional<Eigen::Isometry3d> X_WO;  ///< the object's pose, where a marker was seen
    std::string object;                     ///< the object's name, where a marker named it
    /// The table top n . p + offset = 0 in W (unit normal up; perception's Plane), where it was found.
    std::optional<Eigen::Vector4d> table_plane_W;
};

enum class MappingMode {
    Paper,    ///< Table I over the axis-aligned extremes in W, as printed (row 3's misprint handled)
    Oriented  ///< the same table over the extremes taken along the approach frame's own axes
};
std::string modeName(MappingMode mode);
/// "paper" or "oriented"; throws InputError naming `where` otherwise.
MappingMode parseMode(const std::string& name, const std::string& where = "--mode");

/// Robust 3D line fit: RANSAC over every pair of points (deterministic), then a least-squares (PCA)
/// line through the inliers.
struct LineFitOptions {
    double inlier_distance_m = 0.015;  ///< a point within this distance of a candidate line supports it
    int min_points = 4;                ///< fewer points give no line
    double min_extent_m = 0.03;        ///< inliers spanning less than this along the line give no line
};

struct LineFit {
    Eigen::Vector3d point_W = Eigen::Vector3d::Zero();       ///< the inliers' centroid
    Eigen::Vector3d direction_W = Eigen::Vector3d::UnitX();  ///< unit, oriented with the track's order
    std::vector<bool> inlier;                                ///< per input point
    int inliers = 0;
    double rms_m = 0.0;     ///< RMS distance of the inliers from the line
    double extent_m = 0.0;  ///< the inliers' span along the line
};

/// Fits a line to `points` given in time order; the direction points from earlier to later points.
/// Returns no line (nullopt) when there are too few points or they do not move far enough.
std::optional<LineFit> fitLine(const std::vector<Eigen::Vector3d>& points, const LineFitOptions& options = {});

struct MappingOptions {
    MappingMode mode = MappingMode::Paper;
    LineFitOptions line;
    /// Paper mode: Table I assumes the approach is along its type's axis of W (types 1, 2: +x; 3, 4:
    /// +y; 5, 6: -z), so the approach frame's x is that axis, and the fitted line only confirms it:
    /// a line more than this far from the axis gives no result (the track and the recognised type
    /// disagree). The centroid track of a real hand bows and is seen only in part (the synthetic
    /// demonstrations' tracks lie 1 to 30 degrees off their chord), which is why the axis, not the
    /// raw line, is paper mode's direction. Oriented mode always takes the fitted line.
    double paper_max_axis_deviation_deg = 45.0;
};

/// The mapped grasp (grasp.json).
struct GraspMapping {
    int human_type = 0, robot_type = 0;
    MappingMode mode = MappingMode::Paper;
    Eigen::Isometry3d X_WA = Eigen::Isometry3d::Identity();  ///< approach frame in W
    Eigen::Isometry3d X_WT = Eigen::Isometry3d::Identity();  ///< target frame in W (A's orientation)
    Eigen::Vector3d c1_W = Eigen::Vector3d::Zero(), c2_W = Eigen::Vector3d::Zero();  ///< contact points
    double width_m = 0.0;                                                            ///< grasp width W, metres
    std::optional<Eigen::Isometry3d> X_WO;         ///< object pose at the demonstration
    std::string object;                            ///< its name, where known
    std::optional<Eigen::Vector4d> table_plane_W;  ///< n (xyz) and offset (w): n . p + w = 0 on the table top
    LineFit line;                                  ///< the fitted approach line
    /// The track's reliable part was too short for a line: paper mode took the type's axis.
    bool line_from_type = false;
    double line_axis_deviation_deg = 0.0;  ///< angle of the line from the type's axis
    int track_points = 0;                  ///< approach-stage points the fit saw
};

/// A mapping, or why there is none (an expected "no result": too short a track, no candidates).
using MappingResult = Outcome<GraspMapping>;

/// The gripper frame's rotation R_WG from an approach direction (x) and a robot type: y is the
/// type's closing axis of W (closingAxisW) made orthogonal to x, z = x cross y. Throws InputError for
/// a type outside 1..6; asserts that the approach is not along the closing axis.
Eigen::Matrix3d gripperRotation(const Eigen::Vector3d& approach_W, int robot_type);

/// Maps an observation to a grasp. Throws InputError for a human type outside 1..9; returns no
/// result with a reason when the approach-stage track gives no line or there are no candidates.
MappingResult mapGrasp(const MappingInput& input, const MappingOptions& options = {});

/// Reads observation.json (interfaces.md). The human type is `human_type_override` when given
/// (> 0), else recognition.human_type; InputError names the file and field when neither is there,
/// or when a field is malformed.
MappingInput mappingInputFromObservation(const nlohmann::json& observation, const std::string& file,
                                         int human_type_override = 0);

/// An observation-like input from a synthetic truth.json, so mapping is tested against truth: the
/// hand centroids up to approach_end_frame as the track, occluded_extremes_W as the candidates' box,
/// human_type as the recognised type, X_WO. Throws InputError naming the file and field.
MappingInput mappingInputFromTruth(const nlohmann::json& truth, const std::string& file);

/// grasp.json (interfaces.md), with the frames in O where X_WO is known, and the fitted line.
nlohmann::json graspToJson(const GraspMapping& grasp);
/// Reads grasp.json; InputError names the file and field.
GraspMapping graspFromJson(const nlohmann::json& doc, const std::string& file);

/// The same grasp carried to another object pose: every W quantity G is replaced by
/// X_WO_new * X_WO^-1 * G. Needs grasp.X_WO (asserted).
GraspMapping carryGrasp(const GraspMapping& grasp, const Eigen::Isometry3d& X_WO_new);

}  // namespace grasp::grasping
