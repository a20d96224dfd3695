#include "app/capture_session.h"

#include <chrono>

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
            {
                const std::lock_guard<std::mutex> lock(mutex_);
                live_.info = frames->info().recording;
            }
            capture::RecordOptions options;
            options.max_frames = max_frames > 0 ? max_frames : -1;
            options.on_frame = [this](const capture::TimedFrame& f, const capture::SourceStats& stats,
                                      std::uint64_t bytes) {
                const std::lock_guard<std::mutex> lock(mutex_);
                const auto now = std::chrono::steady_clock::now();
                if (live_.frames == 0) first_time_s_ = f.time_s, first_wall_ = now;
                live_.seconds = f.time_s - first_time_s_;
                live_.wall_seconds = std::chrono::duration<double>(now - first_wall_).count();
                live_.bytes = bytes;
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
        const std::string start = capture::stillStartAccount(report);
        if (start.rfind("warning", 0) == 0) log_.warning(start);
        else log_.info(start);
        last_ = report;
        return report;
    } catch (const InputError& e) {
        log_.error(e.what());
    } catch (const UnavailableError& e) {
        log_.error(e.what());
    }
    return std::nullopt;
}

void CaptureSession::startCalibration(const std::filesystem::path& recording, const std::filesystem::path& board) {
    if (calibration_task_) throw InputError("a calibration is running already");
    if (task_) throw InputError("a recording is running: calibrate once it is whole");
    calibration_error_.clear();
    calibration_task_ = std::make_unique<BackgroundTask<Calibrated>>(
        "calibrating " + recording.filename().string(), [recording, board](const auto&) {
            const perception::CalibrationBoard b = perception::loadCalibrationBoard(board);
            const rgbd::RecordingReader reader(recording);
            Calibrated out{recording, board, perception::calibrateCamera(reader, b)};
            perception::writeCalibration(recording, out.calibration, board.string(), true);
            return out;
        });
    log_.info("calibrating the camera of " + recording.filename().string() + " from " + board.string());
}

std::optional<CaptureSession::Calibrated> CaptureSession::takeCalibration() {
    if (!calibration_task_ || !calibration_task_->done()) return std::nullopt;
    std::unique_ptr<BackgroundTask<Calibrated>> task = std::move(calibration_task_);
    try {
        Calibrated c = task->take();
        const perception::CameraCalibration& k = c.calibration;
        log_.info(formatText("%s: X_WC from %zu board markers, corners %.2f px RMS, %d depth points %.1f mm RMS",
                             c.recording.filename().string().c_str(), k.markers_used.size(), k.reprojection_px,
                             k.depth_points, k.plane_rms_mm));
        last_calibration_ = c;
        return c;
    } catch (const InputError& e) {
        calibration_error_ = e.what();
        log_.error(e.what());
    }
    return std::nullopt;
}

}  // namespace grasp::studio
