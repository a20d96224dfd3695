#include "robot/ik.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "core/errors.h"
#include "core/format.h"

namespace grasp::robot {
namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;

// The error twist from the current pose to the target, in W: position, then rotation vector.
Vector6d poseError(const Eigen::Isometry3d& X, const Eigen::Isometry3d& target) {
    Vector6d e;
    e.head<3>() = target.translation() - X.translation();
    const Eigen::AngleAxisd aa(target.linear() * X.linear().transpose());
    e.tail<3>() = aa.angle() * aa.axis();
    return e;
}

ArmJoints clampToLimits(const ArmJoints& q, const std::array<JointInfo, 6>& joints) {
    ArmJoints out = q;
    for (int k = 0; k < 6; ++k) out[k] = std::min(joints[k].upper_rad, std::max(joints[k].lower_rad, out[k]));
    return out;
}

struct Attempt {
    ArmJoints q;
    double pos = 0.0, rot = 0.0;
    bool ok = false;
};

Attempt descend(const HiroModel& model, Arm arm, const Eigen::Isometry3d& target, const ArmJoints& seed,
                const IkOptions& o) {
    const auto& joints = model.armJoints(arm);
    Vector6d w;
    w << 1, 1, 1, o.rotation_weight_m, o.rotation_weight_m, o.rotation_weight_m;
    ArmJoints q = clampToLimits(seed, joints);
    double lambda = o.damping;
    Vector6d e = poseError(model.forward(arm, q), target);
    double cost = e.cwiseProduct(w).squaredNorm();
    for (int it = 0; it < o.max_iterations; ++it) {
        if (e.head<3>().norm() < o.position_tolerance_m && e.tail<3>().norm() < o.orientation_tolerance_rad) break;
        const Eigen::Matrix<double, 6, 6> J = w.asDiagonal() * model.jacobian(arm, q);
        const Vector6d ew = e.cwiseProduct(w);
        const Eigen::Matrix<double, 6, 6> A = J.transpose() * J + lambda * Eigen::Matrix<double, 6, 6>::Identity();
        ArmJoints dq = A.ldlt().solve(J.transpose() * ew);
        const double n = dq.cwiseAbs().maxCoeff();
        if (n > o.max_step_rad) dq *= o.max_step_rad / n;
        const ArmJoints q2 = clampToLimits(q + dq, joints);
        const Vector6d e2 = poseError(model.forward(arm, q2), target);
        const double cost2 = e2.cwiseProduct(w).squaredNorm();
        if (cost2 < cost) {
            q = q2, e = e2, cost = cost2;
            lambda = std::max(1e-9, lambda * 0.3);
        } else {
            lambda *= 10.0;
            if (lambda > 1e3) break;  // stuck: at a limit or at the edge of the workspace
        }
    }
    Attempt a{q, e.head<3>().norm(), e.tail<3>().norm(), false};
    a.ok = a.pos < o.position_tolerance_m && a.rot < o.orientation_tolerance_rad;
    return a;
}

}  // namespace

std::pair<double, int> limitMargin(const ArmJoints& q, const std::array<JointInfo, 6>& joints) {
    double best = std::numeric_limits<double>::infinity();
    int which = 0;
    for (int k = 0; k < 6; ++k) {
        const double m = std::min(q[k] - joints[k].lower_rad, joints[k].upper_rad - q[k]);
        if (m < best) best = m, which = k;
    }
    return {best, which};
}

namespace {
std::string outOfReach(const HiroModel& model, Arm arm, double shoulder_distance_m) {
    return armName(arm) + " arm: out of reach by " +
           formatText("%.3f m (the target is %.3f m from the shoulder, the arm reaches at most %.3f m)",
                      shoulder_distance_m - model.maxReachM(arm), shoulder_distance_m, model.maxReachM(arm));
}
}  // namespace

IkResult solveIk(const HiroModel& model, Arm arm, const Eigen::Isometry3d& X_WL, const IkOptions& o,
                 const std::optional<ArmJoints>& reference) {
    const auto& joints = model.armJoints(arm);
    std::vector<ArmJoints> seeds;
    if (reference) seeds.push_back(*reference);
    seeds.push_back(initPose(arm));
    seeds.push_back(factoryInitPose(arm));
    seeds.push_back(resetPose(arm));
    std::mt19937_64 rng(12345 + static_cast<int>(arm));
    for (int s = 0; s < o.random_seeds; ++s) {
        ArmJoints q;
        for (int k = 0; k < 6; ++k)
            q[k] = std::uniform_real_distribution<double>(joints[k].lower_rad, joints[k].upper_rad)(rng);
        seeds.push_back(q);
    }

    IkResult r;
    // Beyond the arm's length no seed can succeed: the shoulder point stays put whatever JOINT0
    // does (its axis passes through it), and the links after it are rigid lengths.
    const double shoulder_distance = (X_WL.translation() - model.shoulderW(arm)).norm();
    if (shoulder_distance > model.maxReachM(arm) + o.position_tolerance_m) {
        r.q = seeds.front();
        r.position_error_m = shoulder_distance - model.maxReachM(arm);
        r.reason = outOfReach(model, arm, shoulder_distance);
        return r;
    }
    std::optional<Attempt> best_ok, closest;
    double best_score = -std::numeric_limits<double>::infinity();
    for (const ArmJoints& seed : seeds) {
        const Attempt a = descend(model, arm, X_WL, seed, o);
        ++r.seeds_tried;
        if (a.ok) {
            ++r.seeds_solved;
            const double score = reference ? -(a.q - *reference).norm() : limitMargin(a.q, joints).first;
            if (score > best_score) best_score = score, best_ok = a;
            // With a reference, the first solution from it is what a continuous motion wants.
            if (reference && r.seeds_tried == 1) break;
        } else if (!closest ||
                   a.pos + o.rotation_weight_m * a.rot < closest->pos + o.rotation_weight_m * closest->rot) {
            closest = a;
        }
    }
    const Attempt& chosen = best_ok ? *best_ok : *closest;
    r.ok = chosen.ok;
    r.q = chosen.q;
    r.position_error_m = chosen.pos;
    r.orientation_error_rad = chosen.rot;
    const auto [margin, which] = limitMargin(chosen.q, joints);
    r.margin_rad = margin;
    r.margin_joint = joints[which].name;
    if (r.ok) return r;

    // Why not: out of reach, joints at their limits, the orientation left over.
    const std::string who = armName(arm) + " arm";
    if (shoulder_distance > model.maxReachM(arm)) {
        r.reason = outOfReach(model, arm, shoulder_distance);
        return r;
    }
    std::string at_limits;
    for (int k = 0; k < 6; ++k) {
        const double lo = chosen.q[k] - joints[k].lower_rad, hi = joints[k].upper_rad - chosen.q[k];
        if (lo < o.limit_epsilon_rad || hi < o.limit_epsilon_rad)
            at_limits += (at_limits.empty() ? "" : ", ") + joints[k].name +
                         (lo < hi ? formatText(" at its lower limit %.3f rad", joints[k].lower_rad)
                                  : formatText(" at its upper limit %.3f rad", joints[k].upper_rad));
    }
    r.reason = who + ": no solution from " + std::to_string(r.seeds_tried) + " seeds; the closest misses by " +
               formatText("%.1f mm in position and %.1f deg in orientation", 1000.0 * chosen.pos,
                          chosen.rot * 180.0 / M_PI) +
               (at_limits.empty()
                    ? std::string(" (no joint at a limit: at the edge of the workspace for this orientation)")
                    : "; " + at_limits);
    return r;
}

std::vector<IkResult> solveIkSequence(const HiroModel& model, Arm arm, const std::vector<Eigen::Isometry3d>& X_WL,
                                      const IkOptions& options, const ArmJoints& start) {
    std::vector<IkResult> out;
    ArmJoints previous = start;
    for (const auto& X : X_WL) {
        out.push_back(solveIk(model, arm, X, options, previous));
        if (!out.back().ok) break;
        previous = out.back().q;
    }
    return out;
}

ArmChoice parseArmChoice(const std::string& name, const std::string& where) {
    if (name == "auto") return ArmChoice::Auto;
    if (name == "left") return ArmChoice::Left;
    if (name == "right") return ArmChoice::Right;
    throw InputError(where + ": arm '" + name + "' is not auto, left or right");
}

}  // namespace grasp::robot
