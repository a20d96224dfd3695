// Dispatch: sending a checked plan to HIRO. Three targets (interfaces.md):
//   file:DIR  trajectory.json and a hironx_client Python script (file_dispatch.h)
//   ros       trajectory_msgs/JointTrajectory to hironx_ros_bridge's arm controller (ros_dispatch.h)
//   sim       the kinematic simulation (sim.h)
// What is common to them: the report, the refusal of an unsafe plan, the target's name, and the
// timing rule that every target shares (the lead-in to the start pose).
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "robot/plan.h"

namespace grasp::dispatch {

/// What a target did: its name and one line per thing sent (or written, or simulated).
struct DispatchReport {
    std::string target;              ///< "file:DIR", "ros", "sim"
    std::vector<std::string> lines;  ///< human-readable, in the order things were sent
    std::string text() const;        ///< the lines joined with '\n' (with a trailing newline)
};

/// A valid request that is not carried out because the plan failed a safety check (plan.safe() is
/// false). what() is the plan's refusal(); the CLI prints it and exits 3. Nothing has been sent or
/// written when it is thrown.
class PlanRefusedError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

enum class TargetKind { File, Ros, Sim };

struct DispatchTarget {
    TargetKind kind = TargetKind::File;
    std::string dir;  ///< for TargetKind::File: the folder after "file:"
};

/// Parses "file:DIR", "ros" or "sim". Throws InputError naming `where` (e.g. "--to") otherwise.
DispatchTarget parseDispatchTarget(const std::string& text, const std::string& where = "--to");

/// Options every target shares.
struct DispatchOptions {
    /// Seconds given to reach the plan's start pose before its first segment. The start waypoint is
    /// where the plan assumes the arm stands; it is sent as a point at lead_in_s (not at t = 0, which
    /// hrpsys bumps to 1 ms and would jump to from wherever the arm really is), and every later
    /// waypoint's time is shifted by lead_in_s. 2 s lets every HIRO arm joint cross its whole range
    /// within its speed limit (the slowest is xARM_JOINT3: 270 deg at 2.618 rad/s = 1.8 s).
    double lead_in_s = 2.0;
};

/// The checks every target makes before sending anything:
///  - throws PlanRefusedError with plan.refusal() when !plan.safe(), and when the plan carries no
///    checks at all (a plan.json without them is not known to be safe);
///  - throws InputError naming `where` (the plan file) for a plan that cannot be sent: no
///    waypoints, times not increasing, a non-finite joint value, joint names of the other arm, a
///    gripper width outside 0..115.8 mm, or options.lead_in_s < 0.
void checkDispatchable(const robot::Plan& plan, const DispatchOptions& options = {}, const std::string& where = "plan");

/// The arm's six joint names as the robot knows them: LARM_JOINT0..5 or RARM_JOINT0..5.
std::vector<std::string> robotJointNames(robot::Arm arm);

/// hironx_client's group names: "larm"/"rarm" and "lhand"/"rhand".
std::string armGroup(robot::Arm arm);
/// "/larm_controller/command" or "/rarm_controller/command".
std::string controllerTopic(robot::Arm arm);
std::string handGroup(robot::Arm arm);

/// The time at which waypoint i is sent: options.lead_in_s + its time_from_start_s.
double sentTime(const robot::Plan& plan, std::size_t i, const DispatchOptions& options);

}  // namespace grasp::dispatch
