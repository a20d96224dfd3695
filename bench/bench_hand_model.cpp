// The recognised type's hand model on the demo project's box_9 (the thumb hidden under the back of
// the hand): the whole step after observing, as teach, the studio and `observe --db` run it once
// per recording (the scene model again, the 9 fitted frames read, the fit, the model's distance
// on every tracked frame); and on the demo's kettle, the near-range frames' depth from the model.
#include <filesystem>
#include <optional>
#include <string>

#include <benchmark/benchmark.h>

#include "demo_recording.h"
#include "perception/observer.h"
#include "perception/hand_model_approach.h"

namespace fs = std::filesystem;
using namespace grasp;

static void BM_FitHandModelApproach(benchmark::State& state) {
    const auto found = demoRecording(state, "box_9");
    if (!found) return;
    const fs::path rec = *found;
    static const perception::Observation observation = perception::observeRecording(rec);
    std::optional<perception::HandModelApproach> model;
    for (auto _ : state) {
        model = perception::fitHandModelApproach(rgbd::RecordingReader(rec), observation, 9);
        benchmark::DoNotOptimize(model);
    }
    if (model) {
        state.counters["approach_end_frame"] = model->approach_end_frame;
        state.counters["fit_rms_mm"] = model->fit_rms_m * 1000;
        state.counters["taken"] = model->taken;
    }
}
BENCHMARK(BM_FitHandModelApproach)->Unit(benchmark::kMillisecond);

// The near-range frames' depth from the model, once per recording after the fit: the demo's kettle,
// whose wrist and fingers come nearer than the sensor's range in 14 frames.
static void BM_RefineNearRangeTrack(benchmark::State& state) {
    const auto found = demoRecording(state, "kettle_7");
    if (!found) return;
    const fs::path rec = *found;
    static const perception::Observation observation = perception::observeRecording(rec);
    static const std::optional<perception::HandModelApproach> fitted = perception::fitHandModelApproach(
        rgbd::RecordingReader(rec), observation, 7);
    if (!fitted) {
        state.SkipWithError("no hand model fitted on the demo's kettle");
        return;
    }
    int changed = 0;
    for (auto _ : state) {
        perception::Observation o = observation;
        perception::HandModelApproach model = *fitted;
        changed = perception::refineNearRangeTrack(rgbd::RecordingReader(rec), o, model);
        benchmark::DoNotOptimize(o);
    }
    state.counters["near_range_frames"] = static_cast<double>(observation.near_range_frames.size());
    state.counters["frames_changed"] = changed;
}
BENCHMARK(BM_RefineNearRangeTrack)->Unit(benchmark::kMillisecond);
