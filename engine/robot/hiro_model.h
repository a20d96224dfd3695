// HIRO's kinematic model: our URDF (assets/robots/hiro/hiro.urdf, written from hiro.md) loaded with
// urdfdom into one KDL chain per arm, CHEST_JOINT0_Link -> xARM_JOINT5_Link. Frames: W is WAIST
// (x forward, y left, z up, metres); angles in rad.
#pragma once

#include <array>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace grasp::robot {

enum class Arm { Left, Right };
/// "left" / "right".
std::string armName(Arm arm);
/// "LARM" / "RARM", the prefix of the arm's joint names.
std::string armPrefix(Arm arm);

using ArmJoints = Eigen::Matrix<double, 6, 1>;  ///< xARM_JOINT0..5, rad

struct JointInfo {
    std::string name;
    double lower_rad = 0.0, upper_rad = 0.0;
    double velocity_rad_s = 0.0;  ///< the .dae <speed>
};

/// Where the robot models are: $GRASP_ASSETS/robots, else the source tree's assets/robots.
std::filesystem::path robotAssetsDir();

struct HiroModelOptions {
    /// The URDF; empty = robotAssetsDir()/hiro/hiro.urdf.
    std::filesystem::path urdf;
    /// x of xARM_JOINT5's origin in xARM_JOINT4_Link, metres. The .dae kinematics_model and HIRO's
    /// URDF say -0.040; the .dae visual node and NEXTAGE say -0.047 (hiro.md 1.1: check it on the
    /// real robot). Replaces the URDF's value for both arms.
    double joint5_offset_x_m = -0.040;
    /// CHEST_JOINT0 while the arms move (rad); our plans keep the torso still.
    double chest_rad = 0.0;
};

/// The named poses of hiro.md section 2, per arm (J0..J5, rad).
ArmJoints initPose(Arm arm);         ///< goInitial() default (_InitialPose)
ArmJoints factoryInitPose(Arm arm);  ///< goInitial(init_pose_type=1)
ArmJoints resetPose(Arm arm);        ///< euslisp reset-pose

/// The loaded model. Immutable after load(); cheap to copy (shares the chains).
class HiroModel {
public:
    /// Reads and checks the URDF. Throws InputError naming the file when it is missing, malformed,
    /// or lacks a joint or link of HIRO's arms.
    static HiroModel load(const HiroModelOptions& options = {});

    const HiroModelOptions& options() const;
    /// The six joints of an arm, J0..J5, with limits and speeds from the URDF.
    const std::array<JointInfo, 6>& armJoints(Arm arm) const;
    /// All joints of the URDF (15 body joints and 8 finger joints), in file order.
    const std::vector<JointInfo>& allJoints() const;

    /// X_W,J5: the pose of xARM_JOINT5_Link in W.
    Eigen::Isometry3d forward(Arm arm, const ArmJoints& q) const;
    /// The frames of xARM_JOINT0_Link .. xARM_JOINT5_Link in W (six poses).
    std::array<Eigen::Isometry3d, 6> linkPoses(Arm arm, const ArmJoints& q) const;
    /// The 6x6 geometric Jacobian in W (rows: linear then angular velocity of the J5 link origin).
    Eigen::Matrix<double, 6, 6> jacobian(Arm arm, const ArmJoints& q) const;
    /// The shoulder point (xARM_JOINT0's origin) in W.
    Eigen::Vector3d shoulderW(Arm arm) const;
    /// An upper bound of the distance from the shoulder point to the J5 link origin, metres.
    double maxReachM(Arm arm) const;
    /// CHEST_JOINT0_Link in W at options().chest_rad.
    Eigen::Isometry3d X_WChest() const;
    /// HEAD_JOINT0 (neck yaw) and HEAD_JOINT1 (neck pitch), with limits from the URDF.
    const std::array<JointInfo, 2>& headJoints() const;
    /// X_W,HEAD_JOINT1_Link at neck yaw and pitch (rad), the chest at options().chest_rad; angles
    /// outside the URDF's limits are the caller's to refuse (headJoints()).
    Eigen::Isometry3d headPose(double yaw_rad, double pitch_rad) const;

private:
    struct Impl;
    std::shared_ptr<const Impl> impl_;
};

}  // namespace grasp::robot
