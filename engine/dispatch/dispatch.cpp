#include "dispatch/dispatch.h"

#include <cmath>
#include <cstdio>

#include "core/errors.h"
#include "core/format.h"
#include "robot/gripper.h"

namespace grasp::dispatch {

std::string DispatchReport::text() const {
    std::string out;
    for (const auto& line : lines) out += line + "\n";
    return out;
}

DispatchTarget parseDispatchTarget(const std::string& text, const std::string& where) {
    if (text == "ros") return {TargetKind::Ros, ""};
    if (text == "sim") return {TargetKind::Sim, ""};
    if (text.rfind("file:", 0) == 0) {
        const std::string dir = text.substr(5);
        if (dir.empty()) throw InputError(where + ": 'file:' needs a folder, e.g. file:out/dispatch");
        return {TargetKind::File, dir};
    }
    throw InputError(where + ": unknown target '" + text + "' (expected file:DIR, ros or sim)");
}

std::vector<std::string> robotJointNames(robot::Arm arm) {
    std::vector<std::string> names;
    for (int i = 0; i < 6; ++i) names.push_back(robot::armPrefix(arm) + "_JOINT" + std::to_string(i));
    return names;
}

std::string armGroup(robot::Arm arm) { return arm == robot::Arm::Left ? "larm" : "rarm"; }
std::string controllerTopic(robot::Arm arm) { return "/" + armGroup(arm) + "_controller/command"; }
std::string handGroup(robot::Arm arm) { return arm == robot::Arm::Left ? "lhand" : "rhand"; }

double sentTime(const robot::Plan& plan, std::size_t i, const DispatchOptions& options) {
    return options.lead_in_s + plan.waypoints.at(i).time_from_start_s;
}

void checkDispatchable(const robot::Plan& plan, const DispatchOptions& options, const std::string& where) {
    if (plan.checks.empty())
        throw PlanRefusedError(
            "the plan carries no safety checks (joint limits, speeds, table clearance), nothing "
            "was sent; plan it again with grasp-studio plan");
    if (!plan.safe()) {
        const std::string why = plan.refusal();
        throw PlanRefusedError("the plan is unsafe, nothing was sent: " +
                               (why.empty() ? std::string("a check failed") : why));
    }
    auto fail = [&](const std::string& field, const std::string& problem) {
        throw InputError(where + ": " + field + " " + problem);
    };
    if (!std::isfinite(options.lead_in_s) || options.lead_in_s < 0.0)
        fail("lead-in", "must be a non-negative number of seconds");
    if (plan.waypoints.empty()) fail("waypoints", "is empty: nothing to send");
    if (!plan.joint_names.empty()) {
        if (plan.joint_names.size() != 6)
            fail("joint_names", "has " + std::to_string(plan.joint_names.size()) + " names, expected 6");
        const auto expected = robotJointNames(plan.arm);
        for (std::size_t j = 0; j < 6; ++j) {
            const std::string& name = plan.joint_names[j];
            if (name != expected[j] && name != "xARM_JOINT" + std::to_string(j))
                fail("joint_names[" + std::to_string(j) + "]",
                     "is '" + name + "', expected '" + expected[j] + "' for the " + robot::armName(plan.arm) + " arm");
        }
    }
    for (std::size_t i = 0; i < plan.waypoints.size(); ++i) {
        const robot::Waypoint& w = plan.waypoints[i];
        const std::string field = "waypoints[" + std::to_string(i) + "] (" + w.name + ")";
        if (!std::isfinite(w.time_from_start_s) || w.time_from_start_s < 0.0)
            fail(field + ".time_from_start_s", "must be a non-negative number");
        if (i > 0 && !(w.time_from_start_s > plan.waypoints[i - 1].time_from_start_s))
            fail(field + ".time_from_start_s", "is not after the previous waypoint's");
        for (int j = 0; j < 6; ++j)
            if (!std::isfinite(w.q[j])) fail(field + ".positions_rad[" + std::to_string(j) + "]", "is not finite");
        if (!std::isfinite(w.gripper_width_m) || w.gripper_width_m < 0.0 ||
            w.gripper_width_m > robot::kGripperMaxWidthM + 1e-9) {
            fail(field + ".gripper_width_m",
                 formatText("is %.4f m, outside the hand's 0..%.4f m", w.gripper_width_m, robot::kGripperMaxWidthM));
        }
    }
}

}  // namespace grasp::dispatch
