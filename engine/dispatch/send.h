// One way to send a plan to any target (dispatch.h's file:DIR, ros, sim), shared by the CLI's
// dispatch and the studio: the target's options in one struct, its report and, for sim, its figures.
#pragma once

#include <optional>
#include <string>

#include "dispatch/dispatch.h"
#include "dispatch/ros_dispatch.h"
#include "dispatch/sim.h"
#include "robot/plan.h"

namespace grasp::dispatch {

struct SendOptions {
    double lead_in_s = DispatchOptions{}.lead_in_s;  ///< every target: seconds to reach the start pose
    double ros_subscriber_timeout_s = RosDispatchOptions{}.subscriber_timeout_s;  ///< ros: seconds
    std::string plan_file;  ///< file: the plan's file, named in what it writes; may be empty
    /// sim: simulate a plan that failed a check as well, to see what would happen (every target that
    /// moves the robot refuses it always).
    bool simulate_refused_plans = false;
};

struct SendResult {
    DispatchReport report;
    std::optional<SimResult> sim;  ///< the sim target's figures
    /// Whether the request had its result: sent, written, or (sim) the grasp held.
    bool succeeded() const { return !sim || sim->ok; }
};

/// Sends `plan` to `target`. Throws PlanRefusedError for a plan that failed a check (dispatch.h;
/// nothing is sent), InputError for a plan that cannot be sent or a folder that cannot be written,
/// UnavailableError where ROS's master or the controller does not answer. A simulated grasp that
/// does not hold is a result (succeeded() false), not an error.
SendResult send(const robot::Plan& plan, const DispatchTarget& target, const SendOptions& options = {});

}  // namespace grasp::dispatch
