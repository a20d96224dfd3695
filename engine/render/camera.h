// Cameras for the renderer: a pinhole camera from intrinsics (to match the Kinect pixel for pixel)
// and an orbit camera for review. Both end as a CameraView: intrinsics plus the pose X_WC of the
// optical frame C (x right, y down, z forward).
#pragma once

#include <Eigen/Geometry>

#include "rgbd/pinhole.h"

namespace grasp::render {

struct CameraView {
    rgbd::PinholeIntrinsics intrinsics;
    Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
    double near_m = 0.05;  ///< clip distances along z_C, metres
    double far_m = 20.0;

    /// W -> GL eye coordinates (x right, y up, z backwards): diag(1, -1, -1) * X_CW.
    Eigen::Matrix4f viewMatrix() const;
    /// GL clip from eye coordinates, such that pixel centres land where PinholeIntrinsics::project puts them.
    Eigen::Matrix4f projectionMatrix() const;
};

/// The review camera: looks at `target_W` from `distance_m`, at azimuth `yaw_deg` about +z_W
/// (0 = looking from +x towards -x) and elevation `pitch_deg` above the xy plane.
struct OrbitCamera {
    Eigen::Vector3d target_W{0.4, 0.0, 0.0};
    double distance_m = 1.5;
    double yaw_deg = 200.0;
    double pitch_deg = 35.0;
    double fov_y_deg = 45.0;

    Eigen::Vector3d eyeW() const;
    /// The view for an image of width x height pixels.
    CameraView view(int width, int height) const;

    void rotate(double d_yaw_deg, double d_pitch_deg);
    /// Moves the target in the image plane by a fraction of the distance.
    void pan(double right, double up);
    /// Multiplies the distance by `factor` (> 0).
    void zoom(double factor);
};

/// The camera pose that looks from `eye_W` at `target_W` with C's -y as close to +z_W as possible.
Eigen::Isometry3d lookAt(const Eigen::Vector3d& eye_W, const Eigen::Vector3d& target_W,
                         const Eigen::Vector3d& up_W = Eigen::Vector3d::UnitZ());

}  // namespace grasp::render
