#include "dispatch/send.h"

#include "dispatch/file_dispatch.h"

namespace grasp::dispatch {

SendResult send(const robot::Plan& plan, const DispatchTarget& target, const SendOptions& options) {
    SendResult result;
    switch (target.kind) {
        case TargetKind::File: {
            FileDispatchOptions file;
            file.lead_in_s = options.lead_in_s;
            file.plan_file = options.plan_file;
            result.report = dispatchToFiles(plan, target.dir, file);
            break;
        }
        case TargetKind::Ros: {
            RosDispatchOptions ros;
            ros.lead_in_s = options.lead_in_s;
            ros.subscriber_timeout_s = options.ros_subscriber_timeout_s;
            result.report = dispatchToRos(plan, ros);
            break;
        }
        case TargetKind::Sim: {
            // The model the plan was made with (its joint 5 offset), so that sim poses the same arm.
            robot::HiroModelOptions model_options;
            model_options.joint5_offset_x_m = plan.joint5_offset_x_m;
            const robot::HiroModel model = robot::HiroModel::load(model_options);
            SimResult sim;
            if (options.simulate_refused_plans) {
                sim = simulatePlan(model, plan);
                result.report = simulationReport(sim);
            } else {
                result.report = dispatchToSim(model, plan, &sim);
            }
            result.sim = sim;
            break;
        }
    }
    return result;
}

}  // namespace grasp::dispatch
