// The nine pre-grasp types as hand poses: how the hand is turned for each type, its nominal
// pre-shape and where the forearm lies. The virtual Kinect poses its demonstrations from these, and
// perception fits the recognised type's pose to the observed hand (perception/hand_model_approach.h).
#pragma once

#include <cmath>

#include <Eigen/Geometry>

#include "handpose/hand_model.h"

namespace grasp::handpose {

/// The orientation of the hand for a human type (palm facing the approach direction, fingers up
/// for the x and y groups and forward for z, turned by +-90 degrees about the palm normal for
/// rotations 1 and 2), as R_WH.
Eigen::Matrix3d handOrientation(int human_type);

/// The pre-grasp hand shape of a human type (joint angles, before any jitter).
HandPose preGraspAngles(int human_type);

/// How far a wrist bends from straight, at most: extension reaches about 70 degrees and flexion
/// 80, with some deviation on top; past a right angle the hand would fold back over the forearm.
inline constexpr double kMaxWristBendRad = M_PI / 2;

/// `forearm_W` (wrist to elbow), turned back towards the hand's own axis (-x of R_WH) where it
/// bends more than `max_bend_rad` from it; unit.
Eigen::Vector3d withinWristBend(const Eigen::Vector3d& forearm_W, const Eigen::Matrix3d& R_WH, double max_bend_rad);

/// The nominal forearm direction (wrist to elbow, unit, W) for a human type: the operator stands
/// beside the robot on its right (-y) and a little in front, and the wrist bends at most
/// kMaxWristBendRad (from above with the fingers turned towards the operator, types 3 and 9, the
/// forearm rises instead of lying back over the hand).
Eigen::Vector3d forearmDirection(int human_type);

}  // namespace grasp::handpose
