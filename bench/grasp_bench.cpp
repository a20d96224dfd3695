// grasp-bench: the figures the issues ask for. Run build/grasp-bench; add
// --benchmark_repetitions=5 --benchmark_report_aggregates_only=true for medians.
#include <filesystem>
#include <memory>
#include <random>

#include <benchmark/benchmark.h>

#include "headless/headless_studio.h"
#include "rgbd/organized_cloud.h"
#include "rgbd/recording.h"
#include "synth/demonstration.h"
#include "synth/tabletop_demo.h"

namespace fs = std::filesystem;
using namespace grasp;

namespace {

// The tabletop demo, rendered once per process into a temporary folder, with the headless studio
// whose EGL context rendered it.
struct DemoFixture {
    std::unique_ptr<studio::HeadlessStudio> studio;
    fs::path recording;

    static DemoFixture& get() {
        static DemoFixture fixture;
        return fixture;
    }

private:
    DemoFixture() {
        studio = std::make_unique<studio::HeadlessStudio>(studio::HeadlessOptions{1280, 800, 1.0 / 30.0});
        recording = fs::temp_directory_path() / ("grasp-bench-" + std::to_string(std::random_device{}()));
        synth::renderTabletopDemo(recording);
        studio->document().openRecording(recording.string());
    }
    ~DemoFixture() {
        studio.reset();
        std::error_code ec;
        fs::remove_all(recording, ec);
    }
};

void BM_DepthToCloudW_VGA(benchmark::State& state) {
    auto& demo = DemoFixture::get();
    const rgbd::RecordingReader reader(demo.recording);
    const rgbd::RgbdFrame frame = reader.readFrame(reader.frameCount() - 1);
    for (auto _ : state) {
        auto cloud = rgbd::depthToCloudW(frame.depth_mm, reader.info().intrinsics, reader.info().depth_unit_m,
                                         reader.info().X_WC);
        benchmark::DoNotOptimize(cloud.points.data());
    }
    state.SetItemsProcessed(state.iterations() * 640 * 480);
}
BENCHMARK(BM_DepthToCloudW_VGA)->Unit(benchmark::kMillisecond);

void BM_ReadRecordingFrame(benchmark::State& state) {
    auto& demo = DemoFixture::get();
    const rgbd::RecordingReader reader(demo.recording);
    int i = 0;
    for (auto _ : state) {
        auto frame = reader.readFrame(i);
        benchmark::DoNotOptimize(frame.depth_mm.data);
        i = (i + 1) % reader.frameCount();
    }
}
BENCHMARK(BM_ReadRecordingFrame)->Unit(benchmark::kMillisecond);

// One whole headless studio frame at 1280x800: ImGui layout, the 3D view of the frame's cloud
// (about 290k points) and the ImGui draw, finished on the GPU (llvmpipe here).
void BM_HeadlessStudioFrame_1280x800(benchmark::State& state) {
    auto& demo = DemoFixture::get();
    demo.studio->document().playback.goToFrame(demo.studio->document().playback.frameCount() - 1);
    demo.studio->renderFrames(3);
    for (auto _ : state) demo.studio->renderFrames(1);
}
BENCHMARK(BM_HeadlessStudioFrame_1280x800)->Unit(benchmark::kMillisecond);

// The same while stepping through the recording: each frame also reads the PNGs, back-projects
// and uploads the new cloud.
void BM_HeadlessStudioFrame_1280x800_Stepping(benchmark::State& state) {
    auto& demo = DemoFixture::get();
    auto& doc = demo.studio->document();
    for (auto _ : state) {
        doc.playback.goToFrame((doc.playback.frameIndex() + 1) % doc.playback.frameCount());
        demo.studio->renderFrames(1);
    }
}
BENCHMARK(BM_HeadlessStudioFrame_1280x800_Stepping)->Unit(benchmark::kMillisecond);

// A 150-frame virtual Kinect demonstration (mug, type 4, noise on), rendered and written to disk.
void BM_SynthDemonstration_150Frames(benchmark::State& state) {
    DemoFixture::get();  // its EGL context is current
    const fs::path out = fs::temp_directory_path() / ("grasp-bench-synth-" + std::to_string(std::random_device{}()));
    synth::DemoOptions options;
    options.object = "mug";
    options.human_type = 4;
    options.frames = 150;
    for (auto _ : state) synth::generateDemonstration(options, out);
    std::error_code ec;
    fs::remove_all(out, ec);
}
BENCHMARK(BM_SynthDemonstration_150Frames)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
