// The ros target: the plan as one trajectory_msgs/JointTrajectory on hironx_ros_bridge's arm
// controller, /larm_controller/command or /rarm_controller/command (hiro.md 3a), on the ROS master
// in ROS_MASTER_URI. The message names all six joints of the arm (LARM_JOINT0..5 / RARM_JOINT0..5:
// the bridge rejects a goal that lacks one), one point per waypoint with positions in rad and
// time_from_start as sent (dispatch.h: the lead-in, then the plan's times); header.stamp is zero
// ("start on receipt"). The hand has no ROS controller on HIRO: its widths go into the report only.
// roscpp is used only inside ros_dispatch.cpp; this header has no ROS types.
#pragma once

#include <optional>
#include <string>

#include "core/outcome.h"
#include "dispatch/dispatch.h"

namespace grasp::dispatch {

struct RosDispatchOptions : DispatchOptions {
    std::string master_uri;             ///< empty: $ROS_MASTER_URI
    double master_timeout_s = 3.0;      ///< the master must answer within this
    double subscriber_timeout_s = 5.0;  ///< the controller's subscriber must connect within this
    double linger_s = 0.5;              ///< stays up this long after publishing (latched), so it is delivered
};

/// Publishes the plan. In order:
///  - checkDispatchable (PlanRefusedError for an unsafe plan, InputError for one that cannot be sent),
///    before anything touches ROS;
///  - UnavailableError when the master URI is unset, malformed, or the master does not answer within
///    master_timeout_s, and when no subscriber connects to the topic within subscriber_timeout_s
///    (nothing is published then);
///  - ros::init once per process (NoSigintHandler | AnonymousName | NoRosout, the master given as a
///    remapping); a later call with another master URI throws UnavailableError;
///  - a latched publisher, the message, linger_s, the publisher shut down.
/// Returns the report: the topic and master, each point, and the hand's widths (not sent).
DispatchReport dispatchToRos(const robot::Plan& plan, const RosDispatchOptions& options = {});

}  // namespace grasp::dispatch
