#include <cstdio>
#include <filesystem>
#include <memory>

#include "cli/commands.h"
#include "core/json_fields.h"
#include "db/database.h"
#include "pipeline/seed_database.h"
#include "project/project.h"
#include "render/gl_context.h"
#include "synth/demonstration.h"
#include "synth/tabletop_demo.h"

namespace fs = std::filesystem;

namespace grasp::cli {
namespace {

int runValidate(const fs::path& recording) {
    const rgbd::RecordingInfo info = rgbd::validateRecording(recording, progressLine("validating"));
    std::printf("%s: valid recording, %d frames, %dx%d, source %s\n", recording.string().c_str(), info.frame_count,
                info.intrinsics.width, info.intrinsics.height, info.source.c_str());
    return 0;
}

int runPrepare(const fs::path& project_dir, bool force) {
    const project::Project project = project::Project::load(project_dir);
    std::unique_ptr<render::GlContext> context;
    int made = 0;
    for (const auto& entry : project.recordings) {
        if (!force && fs::exists(entry.path / "recording.json")) continue;
        if (entry.generator.is_null()) {
            message("warning: recording '" + entry.name + "' is missing and has no generator");
            continue;
        }
        const JsonReader g(entry.generator, (project.dir / "project.json").string(),
                           "recordings." + entry.name + ".generator");
        const std::string kind = g.string("kind");
        if (kind == "tabletop-demo") {
            synth::TabletopDemoOptions options;
            if (g.has("frames")) options.frames = g.integer("frames");
            if (options.frames < 2 || options.frames > 10000) g.fail("frames", "must be within 2..10000");
            if (!context) context = render::createGlContext("egl");
            synth::renderTabletopDemo(entry.path, options, progressLine("rendering " + entry.name));
        } else if (kind == "virtual-kinect") {
            const synth::DemoOptions options = synth::demoOptionsFromJson(
                entry.generator, (project.dir / "project.json").string(), "recordings." + entry.name + ".generator");
            if (!context) context = render::createGlContext("egl");
            synth::generateDemonstration(options, entry.path, progressLine("rendering " + entry.name));
        } else {
            g.fail("kind", "'" + kind + "' is not a known generator (virtual-kinect, tabletop-demo)");
        }
        ++made;
    }
    std::printf("%s: %d recording(s) generated, %zu listed\n", project.name.c_str(), made, project.recordings.size());

    // The hand-pose database teach recognises with: seeded from the virtual Kinect when absent. It is
    // built under a temporary name and renamed, so an interrupted seed leaves no half database.
    if (!project.database.empty() && !fs::exists(project.database)) {
        const fs::path tmp = project.database.parent_path() / ("." + project.database.filename().string() + ".seeding");
        fs::remove(tmp);
        if (!context) context = render::createGlContext("egl");
        {
            db::Database database = db::Database::create(tmp);
            pipeline::SeedOptions options;
            const pipeline::SeedReport r = pipeline::seedDatabase(database, options,
                                                                  progressLine("seeding the hand-pose database"));
            std::printf("%s: seeded %s with %d hand images (%d right and %d left per type)\n", project.name.c_str(),
                        project.database.string().c_str(), r.added, options.per_type, options.leftPerType());
        }
        for (const char* suffix : {"-wal", "-shm"}) fs::remove(tmp.string() + suffix);
        fs::rename(tmp, project.database);
    }
    return 0;
}

}  // namespace

CommandFamily addRecordingCommands(CLI::App& app) {
    struct Options {
        std::string recording, project;
        bool force = false;
    };
    auto o = std::make_shared<Options>();
    auto* validate = app.add_subcommand("validate",
                                        "check a recording folder frame by frame; exit 1 with the first fault");
    validate->add_option("REC", o->recording, "recording folder")->required();
    auto* prepare = app.add_subcommand(
        "prepare",
        "generate the project's generated recordings that are missing, and seed its hand-pose database when absent");
    prepare->add_option("PROJECT", o->project, "project folder")->required();
    prepare->add_flag("--force", o->force, "regenerate even those that exist");
    return {[=] { return validate->parsed() || prepare->parsed(); },
            [=] { return validate->parsed() ? runValidate(o->recording) : runPrepare(o->project, o->force); }};
}

}  // namespace grasp::cli
