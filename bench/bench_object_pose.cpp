// One frame's object pose from the ArUco marker (engine/perception/object_pose): detection with
// sub-pixel corners, IPPE PnP, the depth plane and the upright snap, on the demo's mug_moved frame 0
// (decoded once, outside the loop). One core; BENCHMARK_MAIN lives in grasp_bench.cpp.
#include <filesystem>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "perception/object_pose.h"
#include "rgbd/recording.h"

namespace fs = std::filesystem;
using namespace grasp;

static void BM_ObjectPose(benchmark::State& state) {
    const fs::path rec = fs::path(GRASP_SOURCE_DIR) / "projects/demo/recordings/mug_moved";
    if (!fs::exists(rec / "recording.json")) {
        state.SkipWithError(("no " + rec.string() + " (run grasp-studio prepare projects/demo)").c_str());
        return;
    }
    const rgbd::RecordingReader reader(rec);
    const std::vector<rgbd::RgbdFrame> frames = {reader.readFrame(0)};
    const auto catalogue = perception::loadMarkerCatalogue();
    perception::ObjectPoseOptions options;
    options.max_frames = 1;
    for (auto _ : state) {
        const auto pose = perception::estimateObjectPose(frames, reader.info(), catalogue, options);
        if (!pose) {
            state.SkipWithError(pose.reason().c_str());
            return;
        }
        benchmark::DoNotOptimize(pose->X_WO);
    }
}
BENCHMARK(BM_ObjectPose)->Unit(benchmark::kMillisecond);
