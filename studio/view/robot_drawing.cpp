#include "view/robot_drawing.h"

#include <algorithm>

#include "robot/gripper.h"

namespace grasp::studio {

void drawSegmentBox(render::Renderer& renderer, const Eigen::Vector3d& p_W, const Eigen::Vector3d& q_W,
                    double thickness_m, const Eigen::Vector3f& color) {
    const Eigen::Vector3d d = q_W - p_W;
    const double length = d.norm();
    if (length < 1e-4) return;
    Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
    X_WB.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitX(), d / length).toRotationMatrix();
    X_WB.translation() = 0.5 * (p_W + q_W);
    renderer.drawBoxSolid(X_WB, Eigen::Vector3f(float(length), float(thickness_m), float(thickness_m)), color);
}

void drawGripper(render::Renderer& renderer, const Eigen::Isometry3d& X_WL, double width_m,
                 const Eigen::Vector3f& color) {
    // In L the fingers point along -x and close along y; their pivots sit 0.0299 m down -x.
    Eigen::Isometry3d X_WPalm = X_WL;
    X_WPalm.translation() = X_WL * Eigen::Vector3d(0.5 * robot::kFingerPivotXM, 0.0, 0.0);
    renderer.drawBoxSolid(X_WPalm, Eigen::Vector3f(float(-robot::kFingerPivotXM), 0.07f, 0.05f), color);
    const double w = std::clamp(width_m, 0.0, robot::kGripperMaxWidthM);
    const auto tips = robot::fingerTipPointsL(w);  // per finger: distal joint, pad end
    const auto fingers = robot::fingerSegmentsL(w, 0.0);
    for (int f = 0; f < 2; ++f) {
        drawSegmentBox(renderer, X_WL * fingers[f].pivot, X_WL * tips[2 * f], 0.012, color);
        // The pad: a thin plate on the closing side, from the distal joint to the tip.
        const Eigen::Vector3d a = X_WL * tips[2 * f], b = X_WL * tips[2 * f + 1];
        Eigen::Isometry3d X_WPad = X_WL;
        X_WPad.translation() = 0.5 * (a + b);
        renderer.drawBoxSolid(X_WPad, Eigen::Vector3f(float((b - a).norm()), 0.008f, 0.022f), color);
    }
}

void drawHiro(render::Renderer& renderer, const robot::HiroModel& model, const robot::ArmJoints& left,
              const robot::ArmJoints& right, double left_width_m, double right_width_m, const RobotColors& colors) {
    // The torso, as the URDF's visuals: WAIST box, CHEST_JOINT0_Link box, head box (hiro.urdf).
    Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
    X_WB.translation() = Eigen::Vector3d(0, 0, -0.05);
    renderer.drawBoxSolid(X_WB, Eigen::Vector3f(0.2f, 0.28f, 0.1f), colors.body);
    const Eigen::Isometry3d X_WChest = model.X_WChest();
    X_WB = X_WChest * Eigen::Translation3d(-0.02, 0, 0.25);
    renderer.drawBoxSolid(X_WB, Eigen::Vector3f(0.22f, 0.2f, 0.46f), colors.body);
    X_WB = X_WChest * Eigen::Translation3d(0.0, 0, 0.5695);
    renderer.drawBoxSolid(X_WB, Eigen::Vector3f(0.05f, 0.05f, 0.06f), colors.joint);
    X_WB = X_WChest * Eigen::Translation3d(0.01, 0, 0.5695 + 0.08);
    renderer.drawBoxSolid(X_WB, Eigen::Vector3f(0.14f, 0.18f, 0.14f), colors.body);

    for (const robot::Arm arm : {robot::Arm::Left, robot::Arm::Right}) {
        const bool is_left = arm == robot::Arm::Left;
        const auto X_WJ = model.linkPoses(arm, is_left ? left : right);
        // Links: boxes between consecutive link origins (coincident ones, like the wrist's, skipped),
        // thinner towards the hand; a joint block at each origin, turned with its link.
        for (int i = 0; i + 1 < 6; ++i)
            drawSegmentBox(renderer, X_WJ[i].translation(), X_WJ[i + 1].translation(), i < 3 ? 0.075 : 0.06,
                           colors.body);
        for (int i = 0; i < 6; ++i)
            renderer.drawBoxSolid(X_WJ[i], Eigen::Vector3f::Constant(i < 3 ? 0.085f : 0.07f), colors.joint);
        drawGripper(renderer, X_WJ[5], is_left ? left_width_m : right_width_m, colors.hand);
    }
}

}  // namespace grasp::studio
