// The paper's grasp types (product.md): nine human pre-grasp types are three approach groups times
// three wrist rotations; six robot types are three wrist directions times two gripper rotations.
#pragma once

#include <string>

#include <Eigen/Core>

namespace grasp::grasping {

enum class ApproachGroup { X = 0, Y = 1, Z = 2 };

/// Throws InputError unless 1 <= human_type <= 9.
void checkHumanType(int human_type);
/// g = (t - 1) / 3.
ApproachGroup approachGroup(int human_type);
/// r = (t - 1) mod 3: 0 neutral, 1 and 2 the wrist turned by +90 and -90 degrees.
int wristRotation(int human_type);
/// 2g + 1 when r = 0, else 2g + 2 (box 7, 8, 9 -> 5, 6; dish 2, 3, 5, 6 -> 2, 4; bottle 1, 4 -> 1, 3).
int robotType(int human_type);
/// "x", "y" or "z".
std::string groupName(ApproachGroup group);
/// The direction a hand of this group moves in, in W: +x, +y, or -z (Table I: types 1, 2 approach
/// along +x, 3, 4 along +y, 5, 6 along -z).
Eigen::Vector3d approachDirectionW(ApproachGroup group);
/// The axis of W the gripper closes along for a robot type (1, 5: y; 2, 4: z; 3, 6: x).
Eigen::Vector3d closingAxisW(int robot_type);

}  // namespace grasp::grasping
