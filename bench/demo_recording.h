// The demo project's recordings, which `grasp-studio prepare projects/demo` renders: benchmarks on
// them skip, saying so, when they are not there. GRASP_SOURCE_DIR comes from bench/CMakeLists.txt.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include <benchmark/benchmark.h>

// The demo project's recording `name`, or none (and the benchmark skipped, saying why).
inline std::optional<std::filesystem::path> demoRecording(benchmark::State& state, const std::string& name) {
    const std::filesystem::path rec = std::filesystem::path(GRASP_SOURCE_DIR) / "projects/demo/recordings" / name;
    if (std::filesystem::exists(rec / "recording.json")) return rec;
    state.SkipWithError(("no " + rec.string() + " (run grasp-studio prepare projects/demo)").c_str());
    return std::nullopt;
}
