// The file:DIR target: the plan as files an operator carries to the robot's PC.
//   DIR/trajectory.json  format "grasp-studio-trajectory", version 1: arm, hironx groups, controller
//                        topic, joint names, points {name, time_from_start_s, positions_rad,
//                        gripper_width_m}, the gripper's open and close widths
//   DIR/hironx_grasp.py  a ready script for hironx_client.HIRONX (RTM, hiro.md 3b):
//                        `python3 hironx_grasp.py HOST` connects to the CORBA name server on HOST,
//                        then per waypoint setJointAnglesOfGroup(group, degrees, tm = the segment's
//                        duration, wait=True), with setHandWidth(hand, mm, tm) where the width
//                        changes (open at the start, the grasp width at the close waypoint);
//                        `--dry-run` prints each call and connects to nothing.
// The folder is written whole or not at all: into a temporary sibling, then swapped in.
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "dispatch/dispatch.h"

namespace grasp::dispatch {

struct FileDispatchOptions : DispatchOptions {
    std::string plan_file;  ///< named in the files' provenance (and in errors); may be empty
};

/// trajectory.json's document. Times are as sent: options.lead_in_s + the plan's (dispatch.h).
nlohmann::json trajectoryToJson(const robot::Plan& plan, const FileDispatchOptions& options = {});

/// hironx_grasp.py's text (Python 2.7 and 3). Angles in degrees, widths in mm, as HIRONX takes them.
std::string hironxScript(const robot::Plan& plan, const FileDispatchOptions& options = {});

/// Writes DIR/trajectory.json and DIR/hironx_grasp.py. Checks the plan first (checkDispatchable:
/// PlanRefusedError for an unsafe plan, InputError for one that cannot be sent), writing nothing
/// then. Creates DIR's parent folders. An existing DIR is replaced only once the new one is whole,
/// and only if it is empty or a previous dispatch (holds trajectory.json); otherwise InputError.
/// Throws InputError when the folder cannot be written.
DispatchReport dispatchToFiles(const robot::Plan& plan, const std::filesystem::path& dir,
                               const FileDispatchOptions& options = {});

}  // namespace grasp::dispatch
