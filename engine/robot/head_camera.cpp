#include "robot/head_camera.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include "core/errors.h"
#include "core/format.h"

namespace grasp::robot {

namespace {

constexpr double kDeg = M_PI / 180.0;

// Position error (metres) and rotation error (radians, as the angle-axis vector) of a neck pose.
Eigen::Matrix<double, 6, 1> poseError(const Eigen::Isometry3d& X, const Eigen::Isometry3d& target) {
    Eigen::Matrix<double, 6, 1> e;
    e.head<3>() = X.translation() - target.translation();
    const Eigen::AngleAxisd turn(X.linear() * target.linear().transpose());
    e.tail<3>() = turn.angle() * turn.axis();
    return e;
}

}  // namespace

Eigen::Isometry3d CameraMount::X_HeadC() const {
    Eigen::Matrix3d optical;
    optical << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // columns: x_C, y_C, z_C in the link
    const Eigen::Matrix3d turn = (Eigen::AngleAxisd(rpy_deg.z() * kDeg, Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(rpy_deg.y() * kDeg, Eigen::Vector3d::UnitY()) *
                                  Eigen::AngleAxisd(rpy_deg.x() * kDeg, Eigen::Vector3d::UnitX()))
                                     .toRotationMatrix();
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = turn * optical;
    X.translation() = position_m;
    return X;
}

CameraMount parseCameraMount(const std::string& text, const std::string& what) {
    std::vector<double> v;
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, ',')) {
        try {
            size_t used = 0;
            v.push_back(std::stod(item, &used));
            if (used != item.size() || !std::isfinite(v.back())) throw std::invalid_argument(item);
        } catch (const std::exception&) {
            throw InputError(what + ": '" + item + "' is not a number (give x,y,z in metres or x,y,z,roll,pitch,yaw)");
        }
    }
    if (v.size() != 3 && v.size() != 6)
        throw InputError(what + ": give x,y,z in metres or x,y,z,roll,pitch,yaw (degrees), not " +
                         std::to_string(v.size()) + " numbers");
    CameraMount m;
    m.position_m = Eigen::Vector3d(v[0], v[1], v[2]);
    if (v.size() == 6) m.rpy_deg = Eigen::Vector3d(v[3], v[4], v[5]);
    return m;
}

Eigen::Isometry3d headCameraPose(const HiroModel& model, const HeadJoints& joints, const CameraMount& mount) {
    const double q[2] = {joints.yaw_rad, joints.pitch_rad};
    for (int k = 0; k < 2; ++k) {
        const JointInfo& j = model.headJoints()[k];
        if (!(q[k] >= j.lower_rad - 1e-9 && q[k] <= j.upper_rad + 1e-9))
            throw InputError(j.name + " " + formatFigure(q[k], "%.4f") + " rad is outside " +
                             formatFigure(j.lower_rad, "%.5f") + ".." + formatFigure(j.upper_rad, "%.5f"));
    }
    return model.headPose(joints.yaw_rad, joints.pitch_rad) * mount.X_HeadC();
}

Outcome<HeadJoints> headJointsForCamera(const HiroModel& model, const Eigen::Isometry3d& X_WC,
                                        const CameraMount& mount) {
    const auto& limits = model.headJoints();
    auto pose = [&](const Eigen::Vector2d& q) { return model.headPose(q[0], q[1]) * mount.X_HeadC(); };
    // Weighted so that a radian counts as much as half a metre, about the camera's distance to the
    // table: both errors then move what it sees by similar amounts.
    auto residual = [&](const Eigen::Vector2d& q) {
        Eigen::Matrix<double, 6, 1> e = poseError(pose(q), X_WC);
        e.tail<3>() *= 0.5;
        return e;
    };
    // A coarse grid over the joints' range finds the basin; Gauss-Newton finishes.
    Eigen::Vector2d best(0, 0);
    double best_cost = 1e300;
    for (double a = limits[0].lower_rad; a <= limits[0].upper_rad; a += 0.05)
        for (double b = limits[1].lower_rad; b <= limits[1].upper_rad; b += 0.05) {
            const double c = residual({a, b}).squaredNorm();
            if (c < best_cost) best_cost = c, best = {a, b};
        }
    for (int iteration = 0; iteration < 30; ++iteration) {
        const Eigen::Matrix<double, 6, 1> e = residual(best);
        Eigen::Matrix<double, 6, 2> J;
        for (int k = 0; k < 2; ++k) {
            Eigen::Vector2d step = best;
            step[k] += 1e-7;
            J.col(k) = (residual(step) - e) / 1e-7;
        }
        const Eigen::Vector2d delta = (J.transpose() * J).ldlt().solve(-J.transpose() * e);
        best += delta;
        for (int k = 0; k < 2; ++k) best[k] = std::clamp(best[k], limits[k].lower_rad, limits[k].upper_rad);
        if (delta.norm() < 1e-12) break;
    }
    const Eigen::Matrix<double, 6, 1> e = poseError(pose(best), X_WC);
    const double position_mm = 1000.0 * e.head<3>().norm(), angle_deg = e.tail<3>().norm() / kDeg;
    if (position_mm > 1.0 || angle_deg > 0.05)
        return Outcome<HeadJoints>::none(
            "no neck pose puts the camera there with this mount: the nearest (HEAD_JOINT0 " +
            formatFigure(best[0], "%.4f") + ", HEAD_JOINT1 " + formatFigure(best[1], "%.4f") + " rad) is " +
            formatFigure(position_mm, "%.1f") + " mm and " + formatFigure(angle_deg, "%.2f") + " deg away");
    return HeadJoints{best[0], best[1]};
}

}  // namespace grasp::robot
