// map (observation -> grasp.json, engine/grasp/mapping) and, as they land, plan and dispatch.
#include <cstdio>
#include <filesystem>
#include <memory>

#include "cli/commands.h"
#include "core/errors.h"
#include "core/json_fields.h"
#include "grasp/grasp_types.h"
#include "grasp/mapping.h"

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
    if (!r.grasp) {
        std::fprintf(stderr, "no grasp: %s\n", r.reason.c_str());
        return 3;
    }
    const grasping::GraspMapping& g = *r.grasp;
    const fs::path out = a.out.empty() ? fs::path(a.input).parent_path() / "grasp.json" : fs::path(a.out);
    writeJsonFileAtomic(out, grasping::graspToJson(g));
    const Eigen::Vector3d d = g.X_WA.linear().col(0), t = g.X_WT.translation();
    std::printf("%s: human type %d -> robot type %d (%s mode), approach [%.3f %.3f %.3f] from %d of %d track points, "
                "target [%.3f %.3f %.3f] m, width %.1f mm -> %s\n",
                a.input.c_str(), g.human_type, g.robot_type, grasping::modeName(g.mode).c_str(), d.x(), d.y(), d.z(),
                g.line.inliers, g.track_points, t.x(), t.y(), t.z(), 1000.0 * g.width_m, out.string().c_str());
    return 0;
}

}  // namespace

CommandFamily addGraspCommands(CLI::App& app) {
    auto m = std::make_shared<MapArgs>();
    auto* map = app.add_subcommand(
        "map", "approach frame, target frame, contact points and width from an observation (Table I); writes "
               "grasp.json (exit 3: no line in the track or no contact candidates)");
    map->add_option("OBS", m->input,
                    "observation.json (or a synthetic recording's truth.json, mapped as if perception were exact)")
        ->required();
    map->add_option("--mode", m->mode, "paper (axis-aligned Table I) or oriented (extremes in the approach frame)")
        ->check(CLI::IsMember({"paper", "oriented"}));
    map->add_option("--out", m->out, "output file (default: grasp.json beside OBS)");
    map->add_option("--type", m->type, "human pre-grasp type 1..9 instead of the recognised one")
        ->check(CLI::Range(1, 9));
    return {[=] { return map->parsed(); }, [=] { return runMap(*m); }};
}

}  // namespace grasp::cli
