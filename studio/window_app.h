#pragma once

#include <filesystem>
#include <optional>

namespace grasp::studio {

/// Opens the studio window (GLFW) and runs until it is closed. Returns the process exit code.
/// Throws UnavailableError, naming the context kinds that work, when no window can be opened.
int runStudioWindow(const std::optional<std::filesystem::path>& project_dir);

}  // namespace grasp::studio
