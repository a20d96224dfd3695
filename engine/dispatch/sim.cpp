#include "dispatch/sim.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/assets.h"
#include "core/errors.h"
#include "core/format.h"
#include "geometry/triangle_mesh.h"
#include "robot/gripper.h"

namespace grasp::dispatch {

std::vector<Eigen::Vector3d> objectSurfaceSamples(const std::string& object, double spacing_m) {
    const auto path = objectAssetsDir() / (object + ".ply");
    std::vector<Eigen::Vector3d> out = geometry::sampleSurface(geometry::loadMesh(path), spacing_m);
    if (out.empty()) throw InputError(path.string() + ": the mesh has no surface to sample");
    return out;
}

SimResult simulatePlan(const robot::HiroModel& model, const robot::Plan& plan, const SimOptions& o) {
    SimResult r;
    if (plan.waypoints.empty()) throw InputError("the plan has no waypoints");
    auto fail = [&](const std::string& why) { r.failures.push_back(why); };

    // The gripper closes at the waypoint named "close"; the reach is everything before it.
    auto close_it = std::find_if(plan.waypoints.begin(), plan.waypoints.end(),
                                 [](const robot::Waypoint& w) { return w.name == "close"; });
    if (close_it == plan.waypoints.end()) throw InputError("the plan has no 'close' waypoint");
    const double t_close_start = (close_it - 1)->time_from_start_s;
    const Eigen::Isometry3d X_WL_closed = model.forward(plan.arm, close_it->q);

    // 1. The pads end on the contacts: on the line from C1 to C2, within the tolerance. They stop
    // where the object is, which is inside C1 and C2 where it is thinner than the mapped width.
    const Eigen::Vector3d pad1_W = X_WL_closed * robot::padCentreL(plan.close_width_m, 0);
    const Eigen::Vector3d pad2_W = X_WL_closed * robot::padCentreL(plan.close_width_m, 1);
    // The planner may have moved the target back along the approach (plan.target_raised_m); the
    // contacts move with it.
    const Eigen::Vector3d back = -plan.target_raised_m * plan.goal.X_WT.linear().col(0);
    // A gripper turned half a turn about its approach axis closes pad 2 on C1: the pads are alike.
    const Eigen::Vector3d& on_c1 = plan.gripper_turned ? pad2_W : pad1_W;
    const Eigen::Vector3d& on_c2 = plan.gripper_turned ? pad1_W : pad2_W;
    r.c1_error_m = (on_c1 - (plan.goal.c1_W + back)).norm();
    r.c2_error_m = (on_c2 - (plan.goal.c2_W + back)).norm();
    r.off_contact_line_m = robot::padsOffContactLine(pad1_W, pad2_W, plan.goal.c1_W + back, plan.goal.c2_W + back);
    if (r.off_contact_line_m > o.contact_tolerance_m)
        fail(formatText(
            "the pads end %.1f mm off the line from C1 to C2 (%.1f mm and %.1f mm from C1 and C2; tolerance %.0f mm)",
            1000.0 * r.off_contact_line_m, 1000.0 * r.c1_error_m, 1000.0 * r.c2_error_m,
            1000.0 * o.contact_tolerance_m));

    r.object_known = !plan.goal.object.empty() && plan.goal.X_WO.has_value();
    if (!r.object_known) {
        fail("the plan names no object pose (no marker seen): the object's place between the fingers is unknown");
    } else {
        std::vector<Eigen::Vector3d> samples = objectSurfaceSamples(plan.goal.object, o.sample_spacing_m);
        for (auto& p : samples) p = *plan.goal.X_WO * p;

        // 2. On the way in (open hand), no finger passes through the object.
        const robot::FingerCollision hit = robot::fingersThroughObject(model, plan, samples, t_close_start,
                                                                       o.time_step_s, o.finger_radius_m);
        r.collision_points = hit.points;
        r.collision_time_s = hit.time_s;
        if (r.collision_points > 0)
            fail(formatText("a finger passes through the object at t = %.2f s (%d surface samples inside it)",
                            r.collision_time_s, r.collision_points));

        // 3. Closed: the object fills the space between the pads and reaches both faces.
        const Eigen::Isometry3d X_LW = X_WL_closed.inverse();
        const double x_pad = robot::padCentreL(plan.close_width_m, 0).x();
        const double half_open = 0.5 * (close_it - 1)->gripper_width_m, half_closed = 0.5 * plan.close_width_m;
        double y_min = std::numeric_limits<double>::infinity(), y_max = -y_min;
        for (const auto& p_W : samples) {
            const Eigen::Vector3d p = X_LW * p_W;
            if (std::abs(p.x() - x_pad) > o.pad_half_length_m || std::abs(p.z()) > o.pad_half_width_m) continue;
            if (std::abs(p.y()) > half_open) continue;
            ++r.object_points_between;
            y_min = std::min(y_min, p.y()), y_max = std::max(y_max, p.y());
        }
        if (r.object_points_between == 0) {
            fail("nothing of the object lies between the closed pads");
        } else {
            r.gap_c1_m = y_min - (-half_closed);
            r.gap_c2_m = half_closed - y_max;
            if (r.gap_c1_m > o.grip_tolerance_m || r.gap_c2_m > o.grip_tolerance_m)
                fail(formatText("the closed pads miss the object by %.1f mm and %.1f mm (it is not held)",
                                1000.0 * r.gap_c1_m, 1000.0 * r.gap_c2_m));
        }
        // 4. Held, the object rises with the gripper.
        if (r.failures.empty()) {
            const Eigen::Vector3d end = model.forward(plan.arm, plan.waypoints.back().q).translation();
            r.lifted_m = plan.goal.table.normal_W.dot(end - X_WL_closed.translation());
        }
    }
    r.ok = r.failures.empty();
    r.summary = r.ok ? formatText("grasp held: pads within %.1f mm of the line C1-C2, object lifted %.0f mm",
                                  1000.0 * r.off_contact_line_m, 1000.0 * r.lifted_m)
                     : r.failures.front();
    return r;
}

DispatchReport dispatchToSim(const robot::HiroModel& model, const robot::Plan& plan, SimResult* result,
                             const SimOptions& options) {
    checkDispatchable(plan);
    const SimResult r = simulatePlan(model, plan, options);
    if (result) *result = r;
    return simulationReport(r);
}

DispatchReport simulationReport(const SimResult& r) {
    DispatchReport report;
    report.target = "sim";
    report.lines.push_back(std::string(r.ok ? "sim: success: " : "sim: FAILED: ") + r.summary);
    report.lines.push_back(
        formatText("sim: pads end %.1f mm from C1 and %.1f mm from C2", 1000.0 * r.c1_error_m, 1000.0 * r.c2_error_m));
    if (r.object_known)
        report.lines.push_back(
            formatText("sim: %d object surface samples between the pads; gaps to the pad faces %.1f / %.1f mm",
                       r.object_points_between, 1000.0 * r.gap_c1_m, 1000.0 * r.gap_c2_m) +
            (r.collision_points ? formatText(", a finger passes through it at t = %.2f s", r.collision_time_s) : ""));
    for (size_t i = 1; i < r.failures.size(); ++i) report.lines.push_back("sim: also: " + r.failures[i]);
    return report;
}

nlohmann::json simResultToJson(const SimResult& r) {
    return {{"ok", r.ok},
            {"summary", r.summary},
            {"c1_error_m", r.c1_error_m},
            {"c2_error_m", r.c2_error_m},
            {"object_known", r.object_known},
            {"object_points_between", r.object_points_between},
            {"gap_c1_m", r.gap_c1_m},
            {"gap_c2_m", r.gap_c2_m},
            {"collision_points", r.collision_points},
            {"collision_time_s", r.collision_time_s},
            {"lifted_m", r.lifted_m},
            {"failures", r.failures}};
}

}  // namespace grasp::dispatch
