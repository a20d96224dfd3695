// map (observation -> grasp.json, engine/grasp/mapping) and plan (grasp.json -> plan.json, engine/robot/plan).
#include <cstdio>
#include <filesystem>
#include <memory>

#include "cli/commands.h"
#include "core/errors.h"
#include "core/json_fields.h"
#include "core/staged_folder.h"
#include "grasp/grasp_types.h"
#include "grasp/mapping.h"
#include "pipeline/plan_in_scene.h"
#include "pipeline/reachability.h"
#include "pipeline/teach.h"
#include "project/project.h"
#include "robot/plan.h"

namespace fs = std::filesystem;

namespace grasp::cli {
namespace {

struct MapArgs {
    std::string input, out, mode = "paper";
    int type = 0;
};

int runMap(const MapArgs& a) {
    const nlohmann::json doc = readJsonFile(a.input);
    const std::string format = doc.is_object() && doc.contains("format") && doc["format"].is_string()
                                   ? doc["format"].get<std::string>()
                                   : "";
    grasping::MappingInput in;
    if (format == "grasp-studio-truth") {
        // A synthetic recording's truth.json: mapping as if perception had been exact (for tests).
        in = grasping::mappingInputFromTruth(doc, a.input);
        if (a.type > 0) grasping::checkHumanType(a.type), in.human_type = a.type;
    } else {
        in = grasping::mappingInputFromObservation(doc, a.input, a.type);
    }
    grasping::MappingOptions options;
    options.mode = grasping::parseMode(a.mode);
    const grasping::MappingResult r = grasping::mapGrasp(in, options);
    if (!r) {
        message("no grasp: " + r.reason());
        return 3;
    }
    const grasping::GraspMapping& g = *r;
    const fs::path out = a.out.empty() ? fs::path(a.input).parent_path() / "grasp.json" : fs::path(a.out);
    writeJsonFileAtomic(out, grasping::graspToJson(g));
    const Eigen::Vector3d d = g.X_WA.linear().col(0), t = g.X_WT.translation();
    std::printf(
        "%s: human type %d -> robot type %d (%s mode), approach [%.3f %.3f %.3f] from %d of %d track points, "
        "target [%.3f %.3f %.3f] m, width %.1f mm -> %s\n",
        a.input.c_str(), g.human_type, g.robot_type, grasping::modeName(g.mode).c_str(), d.x(), d.y(), d.z(),
        g.line.inliers, g.track_points, t.x(), t.y(), t.z(), 1000.0 * g.width_m, out.string().c_str());
    return 0;
}

struct PlanArgs {
    std::string input, scene, out, arm = "auto";
    double joint5_offset_x_m = -0.040;
};

void printChecks(const robot::Plan& plan) {
    for (const robot::PlanCheck& c : plan.checks)
        std::printf("  %-24s %s  %.4g %s (limit %.4g)%s\n", c.name.c_str(), c.ok ? "ok  " : "FAIL", c.value,
                    c.unit.c_str(), c.limit, c.detail.empty() ? "" : ("  " + c.detail).c_str());
}

int runPlan(const PlanArgs& a) {
    const grasping::GraspMapping grasp = grasping::graspFromJson(readJsonFile(a.input), a.input);
    std::optional<pipeline::SceneObservation> scene;
    if (!a.scene.empty()) scene = pipeline::observeScene(a.scene);
    const Outcome<robot::GraspGoal> goal = pipeline::goalInScene(grasp, scene ? &*scene : nullptr);
    if (!goal) {
        message("no plan: " + goal.reason());
        return 3;
    }
    robot::PlanOptions options;
    options.arm = robot::parseArmChoice(a.arm);
    options.model.joint5_offset_x_m = a.joint5_offset_x_m;
    const robot::HiroModel model = robot::HiroModel::load(options.model);
    const robot::PlanResult r = robot::planGrasp(model, *goal, options);
    if (!r.plan) {
        message("no plan: " + r.plan.reason());
        return 3;
    }
    const robot::Plan& plan = *r.plan;
    const fs::path out = a.out.empty() ? fs::path(a.input).parent_path() / "plan.json" : fs::path(a.out);
    nlohmann::json doc = robot::planToJson(plan);
    if (scene) doc["scene"] = pipeline::sceneToJson(*scene);
    writeJsonFileAtomic(out, doc);
    const Eigen::Vector3d t = plan.goal.X_WT.translation();
    std::printf("%s: %s arm, target [%.3f %.3f %.3f] m, width %.1f mm (closes to %.1f), %zu waypoints, %.1f s -> %s\n",
                a.input.c_str(), robot::armName(plan.arm).c_str(), t.x(), t.y(), t.z(), 1000.0 * plan.goal.width_m,
                1000.0 * plan.close_width_m, plan.waypoints.size(), plan.duration_s(), out.string().c_str());
    for (const std::string& note : plan.notes) std::printf("  note: %s\n", note.c_str());
    printChecks(plan);
    if (!plan.safe()) {
        message("unsafe plan refused: " + plan.refusal());
        return 3;
    }
    return 0;
}

struct ReachArgs {
    std::string input, out;
    double step_m = 0.05;
    std::vector<double> x_range{0.25, 0.55}, y_range{-0.30, 0.30}, yaws{-20.0, 0.0, 20.0};
    bool no_sim = false;
};

int runReach(const ReachArgs& a) {
    const grasping::GraspMapping grasp = grasping::graspFromJson(readJsonFile(a.input), a.input);
    pipeline::ReachabilityOptions options;
    options.x_min_m = a.x_range[0], options.x_max_m = a.x_range[1];
    options.y_min_m = a.y_range[0], options.y_max_m = a.y_range[1];
    options.step_m = a.step_m;
    options.yaw_offsets_deg = a.yaws;
    options.simulate = !a.no_sim;
    const robot::HiroModel model = robot::HiroModel::load(options.plan.model);
    ProgressLine progress("reachability");
    const pipeline::ReachabilityMap map = pipeline::reachabilityMap(model, grasp, options,
                                                                    [&progress](int done, int total) {
                                                                        progress.update(done, total);
                                                                        return true;
                                                                    });
    endProgressLine();
    const fs::path dir = a.out.empty() ? fs::path(a.input).parent_path() : fs::path(a.out);
    fs::create_directories(dir);
    writeJsonFileAtomic(dir / "reach.json", pipeline::reachabilityToJson(map));
    pipeline::drawReachabilityMap(map, dir / "reach.png");
    std::printf("%s: held at %d of %zu poses (%d x %d positions, %zu turns each) -> %s\n", a.input.c_str(), map.held(),
                map.poses.size(), map.columns, map.rows, options.yaw_offsets_deg.size(),
                (dir / "reach.png").string().c_str());
    for (const auto& [outcome, count] : map.outcomes()) std::printf("  %4d  %s\n", count, outcome.c_str());
    return 0;
}

struct TeachArgs {
    std::string project, out, mode = "paper", method = "best", db;
    bool reach = false;
};

int runTeach(const TeachArgs& a) {
    const project::Project project = project::Project::load(a.project);
    const fs::path out = a.out.empty() ? fs::path("out") / "teach" / project.name : fs::path(a.out);
    pipeline::TeachOptions options;
    options.mode = grasping::parseMode(a.mode);
    options.method = a.method;
    options.database = a.db;
    options.reachability = a.reach;
    ProgressLine progress("teach");
    // The whole run is written aside and swapped in at its end: a killed teach leaves the last
    // run's report, whole, with every file it names.
    StagedFolder staged(out, "teach report");
    const pipeline::TeachReport report = pipeline::teachProject(
        project, staged.path(), options,
        [&progress](int done, int total, const std::string& what) { progress.update(done, total, what); });
    endProgressLine();
    pipeline::writeTeachReport(report, staged.path());
    staged.commit();
    for (const pipeline::TeachCase& c : report.cases)
        std::printf("  %-12s %s\n", c.demonstration.c_str(),
                    c.stopped_at.empty() ? ("held in " + c.scene + ": " + c.sim_summary).c_str()
                                         : (c.stopped_at + ": " + c.reason).c_str());
    std::printf("%s: %d of %zu demonstrations taught and held in simulation, %.1f s -> %s\n", project.name.c_str(),
                report.succeeded(), report.cases.size(), report.seconds, (out / "report.html").string().c_str());
    return 0;
}

}  // namespace

CommandFamily addGraspCommands(CLI::App& app) {
    auto m = std::make_shared<MapArgs>();
    auto* map = app.add_subcommand(
        "map",
        "approach frame, target frame, contact points and width from an observation (Table I); writes "
        "grasp.json (exit 3: no line in the track or no contact candidates)");
    map->add_option("OBS", m->input,
                    "observation.json (or a synthetic recording's truth.json, mapped as if perception were exact)")
        ->required();
    map->add_option("--mode", m->mode, "paper (axis-aligned Table I) or oriented (extremes in the approach frame)")
        ->check(CLI::IsMember({"paper", "oriented"}));
    map->add_option("--out", m->out, "output file (default: grasp.json beside OBS)");
    map->add_option("--type", m->type, "human pre-grasp type 1..9 instead of the recognised one")
        ->check(CLI::Range(1, 9));

    auto p = std::make_shared<PlanArgs>();
    auto* plan = app.add_subcommand(
        "plan",
        "HIRO inverse kinematics, trajectory and safety checks for grasp.json; writes plan.json (exit 3: no arm "
        "reaches, the scene lacks the object, or a check failed: the plan is written with the reason)");
    plan->add_option("GRASP", p->input, "grasp.json from map")->required();
    plan->add_option("--scene", p->scene, "a recording of the object at another pose: the grasp is carried there");
    plan->add_option("--arm", p->arm, "auto (the arm that reaches with the larger margin), left or right")
        ->check(CLI::IsMember({"auto", "left", "right"}));
    plan->add_option("--joint5-offset", p->joint5_offset_x_m,
                     "x of LARM/RARM_JOINT5 in the JOINT4 link, m (hiro.md 1.1: -0.040, or -0.047 on some robots)");
    plan->add_option("--out", p->out, "output file (default: plan.json beside GRASP)");

    auto r = std::make_shared<ReachArgs>();
    auto* reach = app.add_subcommand(
        "reach",
        "where on the table HIRO can reproduce grasp.json: the object moved over a grid and turned, each pose "
        "planned and run in the kinematic sim; writes reach.json and reach.png");
    reach->add_option("GRASP", r->input, "grasp.json from map (it needs the object's pose from its marker)")
        ->required();
    reach->add_option("--out", r->out, "output folder (default: beside GRASP)");
    reach->add_option("--step", r->step_m, "grid step, m")->check(CLI::Range(0.005, 0.5));
    reach->add_option("--x", r->x_range, "x range of the object's origin in W, m (two values)")->expected(2);
    reach->add_option("--y", r->y_range, "y range, m (two values)")->expected(2);
    reach->add_option("--yaw", r->yaws, "turns about the vertical from the demonstrated yaw, degrees")->delimiter(',');
    reach->add_flag("--no-sim", r->no_sim, "count safe plans without running the sim");

    auto t = std::make_shared<TeachArgs>();
    auto* teach = app.add_subcommand(
        "teach",
        "every demonstration of a project through observe, recognise, map, plan (at another pose of the "
        "object where the project has one) and dispatch sim; writes report.html with pictures of each stage");
    teach->add_option("PROJECT", t->project, "project folder")->required();
    teach->add_option("--out", t->out, "output folder (default out/teach/NAME)");
    teach->add_option("--mode", t->mode, "mapping: paper or oriented")->check(CLI::IsMember({"paper", "oriented"}));
    teach->add_option("--method", t->method, "recogniser: paper or best")->check(CLI::IsMember({"paper", "best"}));
    teach->add_option("--db", t->db, "hand-pose database (default: the project's)");
    teach->add_flag("--reach", t->reach,
                    "also sweep each grasp over the table: where HIRO can reproduce it (reach.png per case, "
                    "a few hundred plans each)");
    return {[=] { return map->parsed() || plan->parsed() || reach->parsed() || teach->parsed(); },
            [=] {
                return map->parsed()     ? runMap(*m)
                       : plan->parsed()  ? runPlan(*p)
                       : reach->parsed() ? runReach(*r)
                                         : runTeach(*t);
            }};
}

}  // namespace grasp::cli
