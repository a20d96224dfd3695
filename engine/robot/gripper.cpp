#include "robot/gripper.h"

#include <algorithm>
#include <cmath>

#include "geometry/segment.h"

namespace grasp::robot {

std::optional<double> fingerAngleForWidth(double width_m) {
    if (!(width_m >= 0.0 && width_m <= kGripperMaxWidthM + 1e-12)) return std::nullopt;
    const double w_mm = width_m * 1000.0;
    const double s = (w_mm / 2.0 + kSafetyM * 1000.0 - kDistalM * 1000.0) / (kProximalM * 1000.0);
    return std::asin(std::min(1.0, std::max(-1.0, s)));
}

std::optional<std::array<double, 4>> handAnglesForWidth(double width_m) {
    const std::optional<double> t = fingerAngleForWidth(width_m);
    if (!t) return std::nullopt;
    return std::array<double, 4>{*t, -*t, -*t, *t};
}

double widthForFingerAngle(double theta_rad) { return 2.0 * (kProximalM * std::sin(theta_rad) + kDistalM - kSafetyM); }

Eigen::Isometry3d X_LG() {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = Eigen::Vector3d(-1.0, 1.0, -1.0).asDiagonal();  // columns: x_G, y_G, z_G in L
    X.translation() = Eigen::Vector3d(-kGraspFrameDepthM, 0.0, 0.0);
    return X;
}

Eigen::Vector3d padCentreL(double width_m, int finger) {
    const double w = std::min(std::max(width_m, 0.0), kGripperMaxWidthM);
    const double theta = fingerAngleForWidth(w).value_or(0.0);
    const double x = kFingerPivotXM - kProximalM * std::cos(theta) - 0.5 * kDistalM;
    return {x, (finger == 0 ? -0.5 : 0.5) * w, 0.0};
}

std::array<FingerSegments, 2> fingerSegmentsL(double width_m, double radius_m) {
    const double w = std::min(std::max(width_m, 0.0), kGripperMaxWidthM);
    const double theta = fingerAngleForWidth(w).value_or(0.0);
    const double x_pivot = kFingerPivotXM, x_knuckle = x_pivot - kProximalM * std::cos(theta);
    const double y_pivot = std::max(kDistalM - kSafetyM, radius_m), y_pad = 0.5 * w + radius_m;
    std::array<FingerSegments, 2> f;
    for (int i = 0; i < 2; ++i) {
        const double s = i == 0 ? -1.0 : 1.0;
        f[i] = {{x_pivot, s * y_pivot, 0.0}, {x_knuckle, s * y_pad, 0.0}, {x_knuckle - kDistalM, s * y_pad, 0.0}};
    }
    return f;
}

double padsOffContactLine(const Eigen::Vector3d& pad1_W, const Eigen::Vector3d& pad2_W, const Eigen::Vector3d& c1_W,
                          const Eigen::Vector3d& c2_W) {
    return std::max(geometry::distanceToSegment(pad1_W, c1_W, c2_W), geometry::distanceToSegment(pad2_W, c1_W, c2_W));
}

bool insideFingers(const std::array<FingerSegments, 2>& fingers, const Eigen::Vector3d& p, double radius_m) {
    for (const FingerSegments& f : fingers)
        if (geometry::distanceToSegment(p, f.pivot, f.knuckle) < radius_m ||
            geometry::distanceToSegment(p, f.knuckle, f.tip) < radius_m)
            return true;
    return false;
}

Eigen::Isometry3d X_LGForWidth(double closed_width_m) {
    Eigen::Isometry3d X = X_LG();
    X.translation() = Eigen::Vector3d(padCentreL(closed_width_m, 0).x(), 0.0, 0.0);
    return X;
}

std::array<Eigen::Vector3d, 4> fingerTipPointsL(double width_m) {
    const double theta = fingerAngleForWidth(std::min(std::max(width_m, 0.0), kGripperMaxWidthM)).value_or(0.0);
    // Proximal segment from the pivot rotated by theta, then the distal pad along -x.
    const double x_joint = kFingerPivotXM - kProximalM * std::cos(theta);
    const double y = 0.5 * width_m;
    return {Eigen::Vector3d(x_joint, -y, 0.0), Eigen::Vector3d(x_joint - kDistalM - 0.001, -y, 0.0),
            Eigen::Vector3d(x_joint, y, 0.0), Eigen::Vector3d(x_joint - kDistalM - 0.001, y, 0.0)};
}

}  // namespace grasp::robot
