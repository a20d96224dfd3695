// `record --source ros` against a real roscore: the demo's box_7 (VGA, 30 fps) published by
// `grasp-studio publish` in its own process for 60 s, recorded by the ros source and the streaming
// writer in this one. Reports the achieved rate, the frames dropped and unpaired, this process's CPU
// share (of one core) and how much its peak memory grew after the first 100 frames.
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <future>

#include <benchmark/benchmark.h>

#include "capture/frame_source.h"
#include "capture/record.h"
#include "demo_recording.h"
#include "support/roscore.h"
#include "support/temp_dir.h"

namespace {

double cpuSeconds() {
    rusage u{};
    ::getrusage(RUSAGE_SELF, &u);
    return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double peakRssMb() {
    rusage u{};
    ::getrusage(RUSAGE_SELF, &u);
    return u.ru_maxrss / 1024.0;
}

void BM_RecordRosVga60s(benchmark::State& state) {
    const auto rec = demoRecording(state, "box_7");
    if (!rec) return;
    grasp::test::Roscore roscore;
    if (const std::string error = roscore.start(); !error.empty()) {
        state.SkipWithError(("no roscore: " + error).c_str());
        return;
    }
    const int repeat = static_cast<int>(state.range(0));
    for (auto _ : state) {
        grasp::test::TempDir tmp("grasp-bench-record");
        const std::string publish = std::string(GRASP_STUDIO_EXE) + " publish '" + rec->string() +
                                    "' --wait-for-subscribers 30 --repeat " + std::to_string(repeat) +
                                    " >/dev/null 2>&1";
        auto publisher = std::async(std::launch::async, [&] { return std::system(publish.c_str()); });
        grasp::capture::RosSourceOptions options;
        options.first_message_timeout_s = 30;
        const auto source = grasp::capture::openRosSource(options);
        double rss_at_100 = 0.0, cpu_at_start = cpuSeconds();
        grasp::capture::RecordOptions record;
        record.on_frame = [&](const grasp::capture::TimedFrame& f, const grasp::capture::SourceStats&, std::uint64_t) {
            if (f.frame.index == 100) rss_at_100 = peakRssMb();
        };
        const auto start = std::chrono::steady_clock::now();
        const grasp::capture::RecordReport report = grasp::capture::recordFromSource(*source, tmp / "captured", record);
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        publisher.get();
        state.SetIterationTime(wall);
        state.counters["frames"] = report.frames;
        state.counters["fps"] = report.frames / std::max(report.source_seconds, 1e-9);
        state.counters["dropped"] = report.stats.dropped;
        state.counters["unpaired"] = report.stats.unpaired;
        state.counters["cpu_share"] = (cpuSeconds() - cpu_at_start) / wall;
        state.counters["rss_growth_mb"] = peakRssMb() - rss_at_100;
        state.counters["peak_rss_mb"] = peakRssMb();
    }
}
// 20 x 90 frames: 60 s at 30 fps.
BENCHMARK(BM_RecordRosVga60s)->Arg(20)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);

}  // namespace
