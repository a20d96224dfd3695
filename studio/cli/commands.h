// The subcommands of grasp-studio, one family per file. Each add* function registers its
// subcommands on the app and returns a runner that main() calls when one of them was chosen.
#pragma once

#include <functional>
#include <string>

#include <CLI/CLI.hpp>

#include "cli/progress.h"
#include "rgbd/recording.h"

namespace grasp::cli {

/// Returns the exit code (interfaces.md: 0 ok, 1 bad input, 2 usage, 3 no result). Engine
/// exceptions propagate to main(), which prints them and exits 1.
using Runner = std::function<int()>;

/// A registered family: `chosen()` says whether one of its subcommands was on the command line.
struct CommandFamily {
    std::function<bool()> chosen;
    Runner run;
};

CommandFamily addRecordingCommands(CLI::App& app);  // validate, prepare
CommandFamily addHeadlessCommand(CLI::App& app);    // headless
CommandFamily addSynthCommands(CLI::App& app);      // synth, assets, contact-sheet
CommandFamily addDbCommands(CLI::App& app);        // db init|import|list|label|remove|restore|undo|redo|export|eval|...
CommandFamily addHlacCommand(CLI::App& app);       // hlac
CommandFamily addObserveCommands(CLI::App& app);   // observe, segment, object-pose
CommandFamily addGraspCommands(CLI::App& app);     // map, plan, teach
CommandFamily addDispatchCommands(CLI::App& app);  // dispatch
CommandFamily addCaptureCommands(CLI::App& app);   // import, record, publish


}  // namespace grasp::cli
