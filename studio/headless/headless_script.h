// Scripted headless sessions: a JSON list of studio actions (open a project or recording, go to a
// frame, set the orbit camera, select a panel, press a key, take screenshots). The format is
// documented in docs/headless-script.md.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace grasp::studio {

inline constexpr const char* kScriptFormat = "grasp-studio-script";
inline constexpr int kScriptVersion = 1;

struct ScriptResult {
    std::vector<std::filesystem::path> screenshots;  ///< the files written, in order
    int failed_actions = 0;  ///< with "keep_going": actions whose error went to the studio's log
};

/// Runs `script` (paths inside it are relative to the script's folder; screenshot paths relative
/// to `out_dir`). Throws InputError naming the script file and the action's index and field when the
/// script is wrong or an action fails, UnavailableError when EGL is not available. With "keep_going":
/// true, an action that fails logs its error in the studio, as the studio does for an operator, and
/// the script goes on (long random sessions).
ScriptResult runHeadlessScript(const std::filesystem::path& script, const std::filesystem::path& out_dir);

}  // namespace grasp::studio
