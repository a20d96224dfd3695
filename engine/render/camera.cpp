#include "render/camera.h"

#include <algorithm>
#include <cmath>

namespace grasp::render {
namespace {
constexpr double kDegToRad = M_PI / 180.0;
}

Eigen::Matrix4f CameraView::viewMatrix() const {
    Eigen::Matrix4d flip = Eigen::Matrix4d::Identity();
    flip(1, 1) = -1.0;
    flip(2, 2) = -1.0;
    return (flip * X_WC.inverse().matrix()).cast<float>();
}

Eigen::Matrix4f CameraView::projectionMatrix() const {
    // Pixel u (centre at integer u) maps to NDC x = 2 (u + 0.5) / width - 1; v likewise with y up.
    // Writing the pinhole model in eye coordinates (x_e = x_C, y_e = -y_C, z_e = -z_C) gives:
    const auto& K = intrinsics;
    const double w = K.width, h = K.height, n = near_m, f = far_m;
    Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
    P(0, 0) = 2.0 * K.fx / w;
    P(0, 2) = 1.0 - 2.0 * (K.cx + 0.5) / w;
    P(1, 1) = 2.0 * K.fy / h;
    P(1, 2) = 2.0 * (K.cy + 0.5) / h - 1.0;
    P(2, 2) = -(f + n) / (f - n);
    P(2, 3) = -2.0 * f * n / (f - n);
    P(3, 2) = -1.0;
    return P.cast<float>();
}

Eigen::Isometry3d lookAt(const Eigen::Vector3d& eye_W, const Eigen::Vector3d& target_W, const Eigen::Vector3d& up_W) {
    const Eigen::Vector3d z = (target_W - eye_W).normalized();
    Eigen::Vector3d x = z.cross(up_W);
    if (x.norm() < 1e-9) x = z.unitOrthogonal();  // looking straight along up
    x.normalize();
    const Eigen::Vector3d y = z.cross(x);
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear().col(0) = x;
    X.linear().col(1) = y;
    X.linear().col(2) = z;
    X.translation() = eye_W;
    return X;
}

Eigen::Vector3d OrbitCamera::eyeW() const {
    const double yaw = yaw_deg * kDegToRad, pitch = pitch_deg * kDegToRad;
    return target_W + distance_m * Eigen::Vector3d(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw),
                                                   std::sin(pitch));
}

CameraView OrbitCamera::view(int width, int height) const {
    CameraView v;
    v.intrinsics.width = width;
    v.intrinsics.height = height;
    const double f = 0.5 * height / std::tan(0.5 * fov_y_deg * kDegToRad);
    v.intrinsics.fx = v.intrinsics.fy = f;
    v.intrinsics.cx = 0.5 * width - 0.5;
    v.intrinsics.cy = 0.5 * height - 0.5;
    v.X_WC = lookAt(eyeW(), target_W);
    v.near_m = std::max(0.01, distance_m * 0.01);
    v.far_m = distance_m * 20.0 + 10.0;
    return v;
}

void OrbitCamera::rotate(double d_yaw_deg, double d_pitch_deg) {
    yaw_deg = std::fmod(yaw_deg + d_yaw_deg + 360.0, 360.0);
    pitch_deg = std::clamp(pitch_deg + d_pitch_deg, -89.0, 89.0);
}

void OrbitCamera::pan(double right, double up) {
    const Eigen::Isometry3d X_WC = lookAt(eyeW(), target_W);
    // C's x is right and y is down in the image.
    target_W += distance_m * (right * X_WC.linear().col(0) - up * X_WC.linear().col(1));
}

void OrbitCamera::zoom(double factor) {
    if (factor > 0) distance_m = std::clamp(distance_m * factor, 0.05, 50.0);
}

}  // namespace grasp::render
