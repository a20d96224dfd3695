#include "grasp/grasp_types.h"

#include "core/errors.h"

namespace grasp::grasping {

void checkHumanType(int t) {
    if (t < 1 || t > 9) throw InputError("human grasp type " + std::to_string(t) + " is outside 1..9");
}

ApproachGroup approachGroup(int t) {
    checkHumanType(t);
    return static_cast<ApproachGroup>((t - 1) / 3);
}

int wristRotation(int t) {
    checkHumanType(t);
    return (t - 1) % 3;
}

int robotType(int t) {
    const int g = static_cast<int>(approachGroup(t));
    return wristRotation(t) == 0 ? 2 * g + 1 : 2 * g + 2;
}

std::string groupName(ApproachGroup g) { return g == ApproachGroup::X ? "x" : g == ApproachGroup::Y ? "y" : "z"; }

Eigen::Vector3d approachDirectionW(ApproachGroup g) {
    switch (g) {
        case ApproachGroup::X: return Eigen::Vector3d::UnitX();
        case ApproachGroup::Y: return Eigen::Vector3d::UnitY();
        case ApproachGroup::Z: return -Eigen::Vector3d::UnitZ();
    }
    return Eigen::Vector3d::UnitX();
}

Eigen::Vector3d closingAxisW(int robot_type) {
    switch (robot_type) {
        case 1:
        case 5: return Eigen::Vector3d::UnitY();
        case 2:
        case 4: return Eigen::Vector3d::UnitZ();
        case 3:
        case 6: return Eigen::Vector3d::UnitX();
        default: throw InputError("robot grasp type " + std::to_string(robot_type) + " is outside 1..6");
    }
}

}  // namespace grasp::grasping
