// dispatch (plan.json -> HIRO, engine/dispatch): file:DIR, ros, sim.
#include <cstdio>
#include <memory>

#include "cli/commands.h"
#include "core/errors.h"
#include "core/json_fields.h"
#include "dispatch/send.h"
#include "robot/plan.h"

namespace grasp::cli {
namespace {

struct DispatchArgs {
    std::string plan, to;
    double lead_in_s = dispatch::SendOptions{}.lead_in_s;
    double timeout_s = dispatch::SendOptions{}.ros_subscriber_timeout_s;
};

int runDispatch(const DispatchArgs& a) {
    const dispatch::DispatchTarget target = dispatch::parseDispatchTarget(a.to);
    const robot::Plan plan = robot::planFromJson(readJsonFile(a.plan), a.plan);
    dispatch::SendOptions options;
    options.lead_in_s = a.lead_in_s;
    options.ros_subscriber_timeout_s = a.timeout_s;
    options.plan_file = a.plan;
    try {
        const dispatch::SendResult result = dispatch::send(plan, target, options);
        std::fputs(result.report.text().c_str(), stdout);
        return result.succeeded() ? 0 : 3;  // a valid request with no result: the grasp does not hold
    } catch (const dispatch::PlanRefusedError& e) {
        message("refused: " + a.plan + ": " + e.what());
        return 3;
    }
}

}  // namespace

CommandFamily addDispatchCommands(CLI::App& app) {
    auto a = std::make_shared<DispatchArgs>();
    auto* cmd = app.add_subcommand(
        "dispatch",
        "sends a plan to HIRO: file:DIR writes trajectory.json and hironx_grasp.py (a hironx_client "
        "script), ros publishes a JointTrajectory to /larm_controller or /rarm_controller on the master "
        "in ROS_MASTER_URI, sim runs it in simulation (exit 3: the plan failed a safety check)");
    cmd->add_option("PLAN", a->plan, "plan.json (grasp-studio plan)")->required();
    cmd->add_option("--to", a->to, "file:DIR, ros or sim")->required()->check([](const std::string& s) {
        try {
            dispatch::parseDispatchTarget(s);
            return std::string();
        } catch (const InputError& e) {
            return std::string(e.what());
        }
    });
    cmd->add_option("--lead-in", a->lead_in_s,
                    "seconds to reach the plan's start pose before its first segment (default 2)")
        ->check(CLI::Range(0.0, 60.0));
    cmd->add_option("--timeout", a->timeout_s, "ros: seconds to wait for the controller's subscriber (default 5)")
        ->check(CLI::Range(0.0, 600.0));
    return {[=] { return cmd->parsed(); }, [=] { return runDispatch(*a); }};
}

}  // namespace grasp::cli
