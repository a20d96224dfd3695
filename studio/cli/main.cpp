// grasp-studio: the one executable. With no subcommand it opens the studio window; every
// subcommand runs the same engine functions the studio calls. Exit codes (interfaces.md):
// 0 success, 1 bad input or data, 2 usage, 3 a valid request with no result.
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "core/errors.h"
#include "core/json_fields.h"
#include "headless/headless_script.h"
#include "project/project.h"
#include "render/gl_context.h"
#include "rgbd/recording.h"
#include "synth/tabletop_demo.h"
#include "window_app.h"

namespace fs = std::filesystem;
using namespace grasp;

namespace {

// Prints "label: done/total" on one line of stderr, rewritten in place.
rgbd::ProgressFn progressLine(const std::string& label) {
    return [label](int done, int total) {
        std::fprintf(stderr, "\r%s: %d/%d", label.c_str(), done, total);
        if (done == total) std::fprintf(stderr, "\n");
        return true;
    };
}

int runValidate(const fs::path& recording) {
    const rgbd::RecordingInfo info = rgbd::validateRecording(recording);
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
            std::fprintf(stderr, "warning: recording '%s' is missing and has no generator\n", entry.name.c_str());
            continue;
        }
        const JsonReader g(entry.generator, (project.dir / "project.json").string(), "recordings." + entry.name + ".generator");
        const std::string kind = g.string("kind");
        if (kind != "tabletop-demo") g.fail("kind", "'" + kind + "' is not a known generator (tabletop-demo)");
        synth::TabletopDemoOptions options;
        if (g.has("frames")) options.frames = g.integer("frames");
        if (options.frames < 2 || options.frames > 10000) g.fail("frames", "must be within 2..10000");
        if (!context) context = render::createGlContext("egl");
        synth::renderTabletopDemo(entry.path, options, progressLine("rendering " + entry.name));
        ++made;
    }
    std::printf("%s: %d recording(s) generated, %zu listed\n", project.name.c_str(), made, project.recordings.size());
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Grasp Studio: teach HIRO a grasp by showing it once.\n"
                 "With no subcommand, opens the studio window."};
    app.set_version_flag("--version", "grasp-studio 0.1.0");
    std::string project_dir;
    app.add_option("--project", project_dir, "project folder to open in the window")->check(CLI::ExistingDirectory);

    auto* headless = app.add_subcommand("headless", "run a scripted studio session on EGL (no display) and write its screenshots");
    std::string script, out_dir = "out";
    headless->add_option("--script", script, "the JSON script (docs/headless-script.md)")->required()->check(CLI::ExistingFile);
    headless->add_option("--out", out_dir, "folder for the screenshots (default: out)");

    auto* validate = app.add_subcommand("validate", "check a recording folder frame by frame; exit 1 with the first fault");
    std::string recording;
    validate->add_option("REC", recording, "recording folder")->required();

    auto* prepare = app.add_subcommand("prepare", "generate the project's generated recordings that are missing");
    std::string prepare_dir;
    bool force = false;
    prepare->add_option("PROJECT", prepare_dir, "project folder")->required();
    prepare->add_flag("--force", force, "regenerate even those that exist");

    app.require_subcommand(0, 1);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? 0 : 2;
    }

    try {
        if (*headless) {
            const auto result = studio::runHeadlessScript(script, out_dir);
            for (const auto& path : result.screenshots) std::printf("%s\n", path.string().c_str());
            return 0;
        }
        if (*validate) return runValidate(recording);
        if (*prepare) return runPrepare(prepare_dir, force);
        return studio::runStudioWindow(project_dir.empty() ? std::nullopt : std::optional<fs::path>(project_dir));
    } catch (const InputError& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
    } catch (const UnavailableError& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
    }
}
