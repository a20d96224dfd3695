// dispatch (plan.json -> HIRO, engine/dispatch): file:DIR, ros, sim.
#include <cstdio>
#include <memory>

#include "cli/commands.h"
#include "core/errors.h"
#include "core/json_fields.h"
#include "dispatch/file_dispatch.h"
#include "dispatch/ros_dispatch.h"
#include "dispatch/sim.h"
#include "robot/plan.h"

namespace grasp::cli {
namespace {

struct DispatchArgs {
    std::string plan, to;
    double lead_in_s = dispatch::DispatchOptions{}.lead_in_s;
    double timeout_s = dispatch::RosDispatchOptions{}.subscriber_timeout_s;
};

int runDispatch(const DispatchArgs& a) {
    const dispatch::DispatchTarget target = dispatch::parseDispatchTarget(a.to);
    const robot::Plan plan = robot::planFromJson(readJsonFile(a.plan), a.plan);
    try {
        dispatch::DispatchReport report;
        switch (target.kind) {
        case dispatch::TargetKind::File: {
            dispatch::FileDispatchOptions options;
            options.lead_in_s = a.lead_in_s;
            options.plan_file = a.plan;
            report = dispatch::dispatchToFiles(plan, target.dir, options);
            break;
        }
        case dispatch::TargetKind::Ros: {
            dispatch::RosDispatchOptions options;
            options.lead_in_s = a.lead_in_s;
            options.subscriber_timeout_s = a.timeout_s;
            report = dispatch::dispatchToRos(plan, options);
            break;
        }
        case dispatch::TargetKind::Sim: {
            robot::HiroModelOptions model_options;
            model_options.joint5_offset_x_m = plan.joint5_offset_x_m;
            dispatch::SimResult result;
            report = dispatch::dispatchToSim(robot::HiroModel::load(model_options), plan, &result);
            if (!result.ok) {
                std::fputs(report.text().c_str(), stdout);
                return 3;  // a valid request with no result: the grasp does not hold
            }
            break;
        }
        }
        std::fputs(report.text().c_str(), stdout);
        return 0;
    } catch (const dispatch::PlanRefusedError& e) {
        std::fprintf(stderr, "refused: %s: %s\n", a.plan.c_str(), e.what());
        return 3;
    }
}

}  // namespace

CommandFamily addDispatchCommands(CLI::App& app) {
    auto a = std::make_shared<DispatchArgs>();
    auto* cmd = app.add_subcommand(
        "dispatch", "sends a plan to HIRO: file:DIR writes trajectory.json and hironx_grasp.py (a hironx_client "
                    "script), ros publishes a JointTrajectory to /larm_controller or /rarm_controller on the master "
                    "in ROS_MASTER_URI, sim runs it in simulation (exit 3: the plan failed a safety check)");
    cmd->add_option("PLAN", a->plan, "plan.json (grasp-studio plan)")->required();
    cmd->add_option("--to", a->to, "file:DIR, ros or sim")
        ->required()
        ->check([](const std::string& s) {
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
    cmd->add_option("--timeout", a->timeout_s,
                    "ros: seconds to wait for the controller's subscriber (default 5)")
        ->check(CLI::Range(0.0, 600.0));
    return {[=] { return cmd->parsed(); }, [=] { return runDispatch(*a); }};
}

}  // namespace grasp::cli
