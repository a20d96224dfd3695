// One of our recording folders as a stream (tests, demos, the Record panel without a sensor).
#include <chrono>
#include <thread>

#include "capture/frame_source.h"

namespace grasp::capture {

namespace {

class ReplaySource : public FrameSource {
public:
    ReplaySource(const std::filesystem::path& recording, bool paced) : reader_(recording), paced_(paced) {
        info_.recording = reader_.info();
        info_.frame_count = reader_.frameCount();
    }
    const SourceInfo& info() const override { return info_; }
    SourceStats stats() const override { return stats_; }

    std::optional<TimedFrame> next() override {
        if (stats_.delivered >= reader_.frameCount()) return std::nullopt;
        const int index = stats_.delivered;
        const double time_s = index / info_.recording.fps;
        if (paced_) {
            // At the recording's rate from the first frame on: a slow reader does not slow the clock.
            if (index == 0) start_ = std::chrono::steady_clock::now();
            std::this_thread::sleep_until(start_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                       std::chrono::duration<double>(time_s)));
        }
        TimedFrame f{reader_.readFrame(index), time_s};
        ++stats_.delivered;
        return f;
    }

private:
    rgbd::RecordingReader reader_;
    bool paced_;
    SourceInfo info_;
    SourceStats stats_;
    std::chrono::steady_clock::time_point start_;
};

}  // namespace

std::unique_ptr<FrameSource> openReplay(const std::filesystem::path& recording, bool paced) {
    return std::make_unique<ReplaySource>(recording, paced);
}

}  // namespace grasp::capture
