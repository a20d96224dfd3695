// A stream of frames written as one of our recording folders: streamed to disk while it arrives
// (RecordingWriter's encoding thread, memory flat), atomic (nothing under the target's name until
// the last frame is written), with what the source could not deliver counted in the report.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include <Eigen/Geometry>

#include "capture/frame_source.h"

namespace grasp::capture {

struct RecordOptions {
    int max_frames = -1;        ///< stop after this many frames; -1: the whole stream
    double max_seconds = -1.0;  ///< stop after this much of the source's time; -1: no limit
    /// The camera's pose in W where the source does not know it (written into recording.json).
    std::optional<Eigen::Isometry3d> X_WC;
    /// Called with each frame once it is queued for writing (a live preview), with the PNG bytes on
    /// disk so far; on the recording's thread.
    std::function<void(const TimedFrame&, const SourceStats&, std::uint64_t bytes_written)> on_frame;
};

struct RecordReport {
    std::filesystem::path recording;
    int frames = 0;
    SourceStats stats;
    double source_seconds = 0.0;  ///< first to last frame on the source's clock
    rgbd::RecordingInfo info;
    std::uint64_t bytes = 0;       ///< PNG bytes written
    std::string camera_pose_from;  ///< the source's account of X_WC ("" where given or not known)
    /// The still start (perception::StillStartWatch over the first second): frames from the start
    /// with nothing moving and no hand, of `start_frames_watched`; where it ended before that, the
    /// frame and why.
    int still_start_frames = 0;
    int start_frames_watched = 0;
    int start_end_frame = -1;
    std::string start_end_reason;
    int reference_frames_needed = 0;  ///< what observe's reference takes (SceneModelOptions)
};

/// One line on the still start for the operator: fine, short, or too short for observe's reference.
std::string stillStartAccount(const RecordReport& report);

/// Writes the source's frames to `out`. Progress is (frames, expected or 0 for a live source);
/// returning false stops the recording early, keeping what was written. Throws InputError for a
/// frame of another size than the first, or an unwritable target; the target is then untouched.
RecordReport recordFromSource(FrameSource& source, const std::filesystem::path& out, const RecordOptions& options,
                              const rgbd::ProgressFn& progress = {});

}  // namespace grasp::capture
