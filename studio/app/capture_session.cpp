#include "app/capture_session.h"

#include "capture/frame_source.h"
#include "core/errors.h"
#include "core/format.h"

namespace grasp::studio {

void CaptureSession::start(const std::string& source, const std::filesystem::path& target, int max_frames,
                           bool import) {
    if (task_) throw InputError("a recording is running already: stop it first");
    if (source.empty()) throw InputError("choose a source to record from");
    source_ = source;
    target_ = target;
    {
        const std::lock_guard<std::mutex> lock(mutex_);
        live_ = {};
    }
    task_ = std::make_unique<BackgroundTask<capture::RecordReport>>(
        (import ? "importing " : "recording ") + source,
        [this, source, target, max_frames, import](const auto& progress) {
            const std::unique_ptr<capture::FrameSource> frames = capture::openFrameSource(source, {}, !import);
            capture::RecordOptions options;
            options.max_frames = max_frames > 0 ? max_frames : -1;
            options.on_frame = [this](const capture::TimedFrame& f, const capture::SourceStats& stats) {
                const std::lock_guard<std::mutex> lock(mutex_);
                if (live_.frames == 0) first_time_s_ = f.time_s;
                live_.seconds = f.time_s - first_time_s_;
                ++live_.frames;
                live_.stats = stats;
                live_.color = f.frame.color.clone();
                live_.depth_mm = f.frame.depth_mm.clone();
                ++live_.revision;
            };
            return capture::recordFromSource(*frames, target, options, progress);
        });
    log_.info(std::string(import ? "importing " : "recording ") + source + " into " + target.string());
}

void CaptureSession::stop() {
    if (task_) task_->cancel();
}

CaptureSession::Live CaptureSession::live() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return live_;
}

std::optional<capture::RecordReport> CaptureSession::takeFinished() {
    if (!task_ || !task_->done()) return std::nullopt;
    std::unique_ptr<BackgroundTask<capture::RecordReport>> task = std::move(task_);
    try {
        capture::RecordReport report = task->take();
        log_.info(formatText("%s: %d frames, %d dropped, %d unpaired", report.recording.string().c_str(), report.frames,
                             report.stats.dropped, report.stats.unpaired));
        last_ = report;
        return report;
    } catch (const InputError& e) {
        log_.error(e.what());
    } catch (const UnavailableError& e) {
        log_.error(e.what());
    }
    return std::nullopt;
}

}  // namespace grasp::studio
