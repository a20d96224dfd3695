// Recording a demonstration from a source, and importing one made elsewhere, into the open project:
// off the UI thread (a sensor's first frame can take seconds), with the newest frame kept for the
// Record panel's live view; and calibrating a recording's camera pose from a board. The UI thread
// starts, stops and polls; the work touches nothing else.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "app/background_task.h"
#include "app/log_buffer.h"
#include "capture/record.h"
#include "perception/camera_calibration.h"

namespace grasp::studio {

class CaptureSession {
public:
    explicit CaptureSession(LogBuffer& log) : log_(log) {}
    /// Stops and waits for a running recording first: its thread writes live_ under mutex_.
    ~CaptureSession() { task_.reset(); }
    CaptureSession(const CaptureSession&) = delete;
    CaptureSession& operator=(const CaptureSession&) = delete;

    /// What the Record panel shows while it runs: the newest frame and the counts.
    struct Live {
        int frames = 0;
        capture::SourceStats stats;
        double seconds = 0.0;       ///< on the source's clock, first to newest frame
        double wall_seconds = 0.0;  ///< on the wall clock, since the first frame
        std::uint64_t bytes = 0;    ///< PNG bytes on disk
        cv::Mat color, depth_mm;
        rgbd::RecordingInfo info;  ///< the source's intrinsics and, where it knows it, X_WC
        int revision = 0;          ///< changes with every new frame shown
    };

    /// Starts writing `source` (as `record --source` takes it) to `target`, at most `max_frames`
    /// (< 1: until stop()); `import` reads as fast as the source gives instead of at its rate.
    void start(const std::string& source, const std::filesystem::path& target, int max_frames, bool import);
    /// Ends a recording; what was written is kept.
    void stop();
    bool running() const { return task_ != nullptr; }
    /// Waits for the running recording or import to end by itself (its frame limit, the source's end).
    void wait() const {
        if (task_) task_->wait();
    }
    Live live() const;
    const std::string& source() const { return source_; }
    const std::filesystem::path& target() const { return target_; }
    /// The report of a run that has finished since the last call; errors go to the log.
    std::optional<capture::RecordReport> takeFinished();
    /// The last finished run, for the panel ("recorded NAME: ...").
    const std::optional<capture::RecordReport>& last() const { return last_; }

    /// Forgets the last run's report, frame and calibration (another project was opened); a running
    /// recording goes on, and is reported when it ends.
    void forget() {
        last_.reset();
        last_calibration_.reset();
        if (!task_) {
            const std::lock_guard<std::mutex> lock(mutex_);
            live_ = {};
        }
    }

    /// What a finished calibration found, and for which recording.
    struct Calibrated {
        std::filesystem::path recording, board;
        perception::CameraCalibration calibration;
    };
    /// Finds `recording`'s X_WC from `board` and writes it into its recording.json (calibrate).
    void startCalibration(const std::filesystem::path& recording, const std::filesystem::path& board);
    bool calibrating() const { return calibration_task_ != nullptr; }
    void waitForCalibration() const {
        if (calibration_task_) calibration_task_->wait();
    }
    /// The calibration finished since the last call (its recording.json written); errors go to the log.
    std::optional<Calibrated> takeCalibration();
    const std::optional<Calibrated>& lastCalibration() const { return last_calibration_; }
    /// Why the last calibration failed ("" when it did not).
    const std::string& calibrationError() const { return calibration_error_; }

private:
    LogBuffer& log_;
    std::unique_ptr<BackgroundTask<capture::RecordReport>> task_;
    std::string source_;
    std::filesystem::path target_;
    std::optional<capture::RecordReport> last_;
    std::unique_ptr<BackgroundTask<Calibrated>> calibration_task_;
    std::optional<Calibrated> last_calibration_;
    std::string calibration_error_;
    mutable std::mutex mutex_;  // guards live_ and first_time_s_ (written on the recording's thread)
    Live live_;
    double first_time_s_ = 0.0;
    std::chrono::steady_clock::time_point first_wall_;
};

}  // namespace grasp::studio
