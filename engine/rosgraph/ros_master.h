// The ROS graph: whether a master answers, and joining it as this process's one roscpp node. No ROS
// types in this header (roscpp stays inside the .cpp files that talk to it).
#pragma once

#include <string>

#include "core/outcome.h"

namespace grasp::rosgraph {

/// Whether a ROS master answers an XML-RPC getPid at `uri` (http://HOST:PORT) within timeout_s.
/// Returns the master's process id, or why there is none (no answer, a malformed URI).
/// Needs no roscpp and no ros::init (tests use it to wait for a roscore they started).
Outcome<int> rosMasterPid(const std::string& uri, double timeout_s);

/// Joins the graph of the master at `master_uri` (empty: $ROS_MASTER_URI) as this process's node,
/// once per process; returns the URI. Throws UnavailableError when no URI is set, the master does not
/// answer within master_timeout_s, or the process already joined another master.
std::string joinRosGraph(const std::string& master_uri, double master_timeout_s);

}  // namespace grasp::rosgraph
