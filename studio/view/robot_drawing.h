// Simple visual geometry for HIRO and its hand in the 3D review view: boxes between the arm's link
// frames (from HiroModel::linkPoses), the waist, chest and head boxes sized like the URDF's visuals,
// and the two-finger gripper drawn from X_LG and fingerTipPointsL. Frames and units as in
// engine/robot: W is WAIST, metres, radians.
#pragma once

#include <Eigen/Geometry>

#include "render/renderer.h"
#include "robot/hiro_model.h"

namespace grasp::studio {

struct RobotColors {
    Eigen::Vector3f body{0.85f, 0.86f, 0.84f};
    Eigen::Vector3f joint{0.45f, 0.47f, 0.50f};
    Eigen::Vector3f hand{0.30f, 0.32f, 0.36f};
};

/// A box of thickness `thickness_m` from p_W to q_W (nothing when they coincide).
void drawSegmentBox(render::Renderer& renderer, const Eigen::Vector3d& p_W, const Eigen::Vector3d& q_W,
                    double thickness_m, const Eigen::Vector3f& color);

/// The hand with its wrist link xARM_JOINT5_Link at X_WL, its fingers opened to `width_m`: the palm,
/// and per finger the proximal segment from its pivot and the distal pad.
void drawGripper(render::Renderer& renderer, const Eigen::Isometry3d& X_WL, double width_m,
                 const Eigen::Vector3f& color);

/// HIRO: waist, chest, head, and both arms (`left`, `right` joint angles) with their hands at the
/// given widths.
void drawHiro(render::Renderer& renderer, const robot::HiroModel& model, const robot::ArmJoints& left,
              const robot::ArmJoints& right, double left_width_m, double right_width_m, const RobotColors& colors = {});

}  // namespace grasp::studio
