// Numeric inverse kinematics for HIRO's arms: damped least squares with the joints clamped to their
// limits, from several seeds. A target the arm cannot reach is an expected "no result": IkResult
// says why (out of reach by how much, which joints sit at their limits, the orientation error),
// never a bare false (hiro.md 4.1: the top complaint of HIRO's users).
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "robot/hiro_model.h"

namespace grasp::robot {

struct IkOptions {
    double position_tolerance_m = 1e-5;       ///< success: position error below this
    double orientation_tolerance_rad = 1e-4;  ///< ... and orientation error below this
    int max_iterations = 300;                 ///< per seed
    double damping = 1e-3;                    ///< Levenberg-Marquardt damping (m^2)
    double rotation_weight_m = 0.2;           ///< metres of error one radian counts for
    double max_step_rad = 0.25;               ///< largest joint change per iteration
    int random_seeds = 12;                    ///< deterministic pseudo-random seeds beyond the named poses
    double limit_epsilon_rad = 1e-3;          ///< a joint this close to a limit "sits at" it
};

struct IkResult {
    bool ok = false;
    ArmJoints q = ArmJoints::Zero();     ///< the solution, or the closest attempt
    double position_error_m = 0.0;       ///< of q
    double orientation_error_rad = 0.0;  ///< of q
    double margin_rad = 0.0;             ///< smallest distance of a joint of q to its limit
    std::string margin_joint;            ///< the joint with that margin
    int seeds_tried = 0, seeds_solved = 0;
    std::string reason;  ///< empty on success
};

/// Solves for X_WL, the pose of xARM_JOINT5_Link in W. Among the seeds that succeed, returns the
/// solution nearest `reference` when given, else the one with the largest joint-limit margin.
IkResult solveIk(const HiroModel& model, Arm arm, const Eigen::Isometry3d& X_WL, const IkOptions& options = {},
                 const std::optional<ArmJoints>& reference = std::nullopt);

/// Solves for several poses along one motion (each one seeded with the previous solution first).
/// Stops at the first failure.
std::vector<IkResult> solveIkSequence(const HiroModel& model, Arm arm, const std::vector<Eigen::Isometry3d>& X_WL,
                                      const IkOptions& options, const ArmJoints& start);

enum class ArmChoice { Auto, Left, Right };
/// "auto", "left" or "right"; InputError naming `where` otherwise.
ArmChoice parseArmChoice(const std::string& name, const std::string& where = "--arm");

/// The smallest distance from q to a joint limit (negative outside one) and that joint's index.
std::pair<double, int> limitMargin(const ArmJoints& q, const std::array<JointInfo, 6>& joints);

}  // namespace grasp::robot
