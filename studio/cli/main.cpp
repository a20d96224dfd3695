// grasp-studio: the one executable. With no subcommand it opens the studio window; every
// subcommand runs the same engine functions the studio calls. Exit codes (interfaces.md):
// 0 success, 1 bad input or data, 2 usage, 3 a valid request with no result.
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "core/errors.h"
#include "window_app.h"

namespace fs = std::filesystem;
using namespace grasp;

int main(int argc, char** argv) {
    // A write past the file-size limit (a quota, a full volume) then fails with EFBIG, which the
    // writers report as an error naming the file, instead of the signal killing us mid-write.
    std::signal(SIGXFSZ, SIG_IGN);
    CLI::App app{
        "Grasp Studio: teach HIRO a grasp by showing it once.\n"
        "With no subcommand, opens the studio window."};
    app.set_version_flag("--version", "grasp-studio 0.1.0");
    std::string project_dir;
    app.add_option("--project", project_dir, "project folder to open in the window")->check(CLI::ExistingDirectory);

    const std::vector<cli::CommandFamily> families = {
        cli::addHeadlessCommand(app), cli::addRecordingCommands(app), cli::addSynthCommands(app),
        cli::addDbCommands(app),      cli::addHlacCommand(app),       cli::addObserveCommands(app),
        cli::addGraspCommands(app),   cli::addDispatchCommands(app),  cli::addCaptureCommands(app),
    };
    app.require_subcommand(0, 1);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? 0 : 2;
    }

    try {
        for (const auto& family : families)
            if (family.chosen()) return family.run();
        return studio::runStudioWindow(project_dir.empty() ? std::nullopt : std::optional<fs::path>(project_dir));
    } catch (const InputError& e) {
        cli::message(std::string("error: ") + e.what());
        return 1;
    } catch (const UnavailableError& e) {
        cli::message(std::string("error: ") + e.what());
        return 1;
    } catch (const RenderError& e) {
        cli::message(std::string("error: ") + e.what());
        return 1;
    } catch (const std::filesystem::filesystem_error& e) {
        // The disk's answer (permission denied, no space): one line naming the path, as for our own errors.
        std::string what = e.what();
        if (what.rfind("filesystem error: ", 0) == 0) what = what.substr(18);
        if (const size_t bracket = what.find(" ["); bracket != std::string::npos) what = what.substr(0, bracket);
        cli::message("error: " + e.path1().string() + ": " + what);
        return 1;
    }
}
