// Table I of the paper, in one place: contact points C1, C2, target T and width W of each robot
// grasp type, from the extremes of the contact candidates.
#pragma once

#include <Eigen/Core>

namespace grasp::grasping {

/// The axis-aligned extremes of a set of points, metres.
struct Extremes {
    Eigen::Vector3d min, max;
    Eigen::Vector3d ave() const { return 0.5 * (min + max); }
};

struct TableOneResult {
    Eigen::Vector3d c1, c2;  ///< contact points, in the frame the extremes were taken in
    Eigen::Vector3d target;
    double width_m;
};

/// Table I, paper mode (axis-aligned extremes in W). Throws InputError for a type outside 1..6.
TableOneResult tableOne(int robot_type, const Extremes& e);

}  // namespace grasp::grasping
