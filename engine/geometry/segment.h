// Point-to-segment distance, for clearance and collision checks.
#pragma once

#include <algorithm>

#include <Eigen/Core>

namespace grasp::geometry {

/// Distance of p from the segment a-b (from a when a = b).
inline double distanceToSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    const Eigen::Vector3d ab = b - a;
    const double len2 = ab.squaredNorm();
    const double s = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    return (a + s * ab - p).norm();
}

}  // namespace grasp::geometry
