#include "handpose/pre_grasp_pose.h"

#include <algorithm>

#include "grasp/grasp_types.h"

namespace grasp::handpose {

using Eigen::Vector3d;
using grasping::ApproachGroup;

Eigen::Vector3d withinWristBend(const Eigen::Vector3d& forearm_W, const Eigen::Matrix3d& R_WH, double max_bend_rad) {
    const Vector3d straight = -R_WH.col(0);  // a straight wrist: the forearm continues the hand backwards
    const Vector3d f = forearm_W.normalized();
    const double bend = std::acos(std::clamp(f.dot(straight), -1.0, 1.0));
    if (bend <= max_bend_rad) return f;
    // Turn it back towards straight in the plane of the two, keeping the side it bends to; folded
    // exactly back, bend it towards the back of the hand (extension).
    Vector3d side = f - f.dot(straight) * straight;
    if (side.norm() < 1e-9) side = R_WH.col(2);
    return (std::cos(max_bend_rad) * straight + std::sin(max_bend_rad) * side.normalized()).normalized();
}

Eigen::Vector3d forearmDirection(int human_type) {
    const ApproachGroup group = grasping::approachGroup(human_type);
    // From above, the forearm goes out to the operator's side and a little up, so that it does not
    // come between the head camera and the hand.
    const Vector3d wanted = group == ApproachGroup::Z
                                ? Vector3d(0.0, -0.9, 0.45)
                                : Vector3d(-grasping::approachDirectionW(group) + Vector3d(0.25, -0.8, 0.35));
    return withinWristBend(wanted, handOrientation(human_type), kMaxWristBendRad);
}

Eigen::Matrix3d handOrientation(int human_type) {
    const ApproachGroup group = grasping::approachGroup(human_type);
    const Vector3d a = grasping::approachDirectionW(group);
    const Vector3d z_H = -a;  // the palm (-z_H) faces where the hand is going
    const Vector3d fingers_neutral = group == ApproachGroup::Z ? Vector3d::UnitX() : Vector3d::UnitZ();
    const int r = grasping::wristRotation(human_type);
    const double turn = r == 0 ? 0.0 : (r == 1 ? M_PI / 2 : -M_PI / 2);
    const Vector3d x_H = Eigen::AngleAxisd(turn, z_H) * fingers_neutral;
    Eigen::Matrix3d R;
    R.col(0) = x_H;
    R.col(1) = z_H.cross(x_H);
    R.col(2) = z_H;
    return R;
}

HandPose preGraspAngles(int human_type) {
    grasping::checkHumanType(human_type);
    HandPose h;
    // An open "C": the fingers curved, the thumb turned out to oppose them.
    const double spreads[4] = {0.14, 0.03, -0.07, -0.17};
    for (int i = 0; i < 4; ++i) h.fingers[i] = {spreads[i], 0.35, 0.45, 0.25};
    h.thumb = ThumbAngles{0.75, 0.15, 0.15, 0.20};
    return h;
}

}  // namespace grasp::handpose
