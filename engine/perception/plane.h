// Planes in 3D and their robust fit: RANSAC on a sample of the points, then least-squares refinement
// on the inliers.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

namespace grasp::perception {

/// The plane n . p + d = 0 with |n| = 1, in the frame of the points it was fitted to.
struct Plane {
    Eigen::Vector3d normal{0, 0, 1};
    double offset = 0.0;  ///< d, metres
    /// Signed distance of p from the plane (positive on the normal's side), metres.
    double distance(const Eigen::Vector3d& p) const { return normal.dot(p) + offset; }
    /// The same plane with the normal flipped when it points away from `towards`.
    Plane orientedTowards(const Eigen::Vector3d& towards) const;
};

struct PlaneFitOptions {
    double inlier_distance_m = 0.01;  ///< RANSAC inlier band (metres), as PCL's SACSegmentation
    int iterations = 300;             ///< RANSAC hypotheses
    int max_sample_points = 20000;    ///< RANSAC scores hypotheses on at most this many points
    std::uint64_t seed = 1;           ///< deterministic sampling
    /// When set, only planes whose normal is within `max_axis_angle_deg` of this axis (either sign)
    /// are accepted (e.g. z_W for a table).
    std::optional<Eigen::Vector3d> axis;
    double max_axis_angle_deg = 30.0;
    int refine_iterations = 3;  ///< least-squares refits on the inliers
};

struct PlaneFit {
    Plane plane;
    int inliers = 0;  ///< points within inlier_distance_m of the refined plane
};

/// Fits the dominant plane. Returns nullopt when fewer than 3 points are given or no hypothesis
/// gathers any inliers. Points must be finite.
std::optional<PlaneFit> fitPlane(const std::vector<Eigen::Vector3f>& points, const PlaneFitOptions& options = {});

/// Least-squares plane through points (the normal is the eigenvector of the smallest eigenvalue of
/// their covariance). Needs at least 3 points.
Plane planeThrough(const std::vector<Eigen::Vector3f>& points);

/// The angle between two planes' normals, degrees, ignoring their sign.
double planeAngleDeg(const Plane& a, const Plane& b);

}  // namespace grasp::perception
