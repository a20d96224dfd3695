// The camera on HIRO's head: where the optical frame C sits for given neck joints, through our HIRO
// model (HEAD_JOINT0 yaw, HEAD_JOINT1 pitch on the chest) and the camera-mount setting, and the neck
// joints that put C at a given pose. Where the camera is fixed on the head is not in the robot's
// model: the mount is a setting, its default the virtual Kinect's (synth/kinect_model.h).
#pragma once

#include <string>

#include <Eigen/Geometry>

#include "core/outcome.h"
#include "robot/hiro_model.h"

namespace grasp::robot {

/// The optical frame in HEAD_JOINT1_Link. With no turn, C looks along the link's x (z_C = x_link),
/// x_C along -y_link and y_C along -z_link; `rpy_deg` turns it further about the link's axes
/// (roll x, pitch y, yaw z, applied as Rz Ry Rx), for a mount that is not square.
struct CameraMount {
    Eigen::Vector3d position_m{0.08, 0.0, 0.16};
    Eigen::Vector3d rpy_deg = Eigen::Vector3d::Zero();

    Eigen::Isometry3d X_HeadC() const;
};

/// "x,y,z" (metres) or "x,y,z,roll,pitch,yaw" (degrees). Throws InputError naming `what`.
CameraMount parseCameraMount(const std::string& text, const std::string& what);

struct HeadJoints {
    double yaw_rad = 0.0;    ///< HEAD_JOINT0
    double pitch_rad = 0.0;  ///< HEAD_JOINT1, positive looks down
};

/// X_WC for the neck at `joints`. Throws InputError naming the joint when it is outside its limits.
Eigen::Isometry3d headCameraPose(const HiroModel& model, const HeadJoints& joints, const CameraMount& mount = {});

/// The neck joints whose camera pose is X_WC, within 1 mm and 0.05 degrees; none, with how near the
/// best neck pose comes, when the mount cannot put the camera there (a camera not on the head).
Outcome<HeadJoints> headJointsForCamera(const HiroModel& model, const Eigen::Isometry3d& X_WC,
                                        const CameraMount& mount = {});

}  // namespace grasp::robot
