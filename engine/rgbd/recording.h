// The recording folder format of interfaces.md: recording.json, color/NNNNNN.png (8-bit colour),
// depth/NNNNNN.png (16-bit millimetres, 0 = no reading), and truth.json for synthetic ones.
// Frames are read and written one at a time; a recording is held in memory whole only where a reader
// is asked to keep what it decodes (one run of the pipeline's stages over a recording).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "core/staged_folder.h"

#include "rgbd/pinhole.h"

namespace grasp::rgbd {

inline constexpr const char* kRecordingFormat = "grasp-studio-recording";
inline constexpr int kRecordingVersion = 1;
/// The only depth unit the format stores: millimetres.
inline constexpr double kDepthUnitM = 0.001;

/// What recording.json says about a recording.
struct RecordingInfo {
    int frame_count = 0;
    double fps = 30.0;
    PinholeIntrinsics intrinsics;
    double depth_unit_m = kDepthUnitM;
    Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();  ///< camera optical frame C in W
    /// Whether X_WC is known: false for a recording from a sensor or another format that nobody has
    /// calibrated yet (recording.json's X_WC is null); perception refuses it (requireCameraPose).
    bool camera_pose_known = true;
    std::string source = "unknown";  ///< e.g. "virtual-kinect", "kinect", "import:<file>"
};

/// Throws InputError for a recording whose camera pose in W is not known, naming the ways to give it.
void requireCameraPose(const RecordingInfo& info, const std::filesystem::path& recording);

/// One registered RGB-D frame.
struct RgbdFrame {
    int index = 0;
    cv::Mat color;     ///< CV_8UC3, BGR order in memory (PNG on disk is RGB)
    cv::Mat depth_mm;  ///< CV_16UC1, millimetres, 0 = no reading
};

/// Path of frame `index`'s image in `kind` ("color" or "depth").
std::filesystem::path framePath(const std::filesystem::path& recording, const std::string& kind, int index);

/// Reads recording.json and checks every field. Throws InputError naming the file and field.
RecordingInfo readRecordingInfo(const std::filesystem::path& recording);

/// Opens a recording and reads its frames on demand, checking each as it is read.
/// Whether a reader keeps the frames it decodes: Keep decodes each frame at most once, so the stages
/// of one run (observation, recognition, the hand model, the object's pose) read the files once, up
/// to kKeptFrameBytes of frames (some 340 at VGA, the first ones read); frames beyond are read again
/// when asked, so a long recording's memory stays flat.
enum class FrameCaching { None, Keep };
inline constexpr std::size_t kKeptFrameBytes = std::size_t(512) << 20;

class RecordingReader {
public:
    /// Throws InputError when recording.json is missing or wrong. Copies share the kept frames.
    explicit RecordingReader(std::filesystem::path recording, FrameCaching caching = FrameCaching::None);

    const RecordingInfo& info() const { return info_; }
    const std::filesystem::path& path() const { return path_; }
    int frameCount() const { return info_.frame_count; }

    /// Loads frame `index` from disk, or from what this reader kept. A kept frame's images are shared
    /// with the cache: read them, clone before writing. Throws InputError naming the file when a PNG
    /// is missing, unreadable, of the wrong size or bit depth. Safe to call from several threads.
    RgbdFrame readFrame(int index) const;

private:
    struct FrameCache;
    std::filesystem::path path_;
    RecordingInfo info_;
    std::shared_ptr<FrameCache> cache_;  ///< null unless FrameCaching::Keep
};

/// Progress of a long operation: (done, total). Returning false asks to stop early.
using ProgressFn = std::function<bool(int done, int total)>;

/// Checks a whole recording, one frame at a time: recording.json, that color/ and depth/ hold exactly
/// frames 0..count-1 and nothing else, and each frame's images. Throws InputError at the first fault.
RecordingInfo validateRecording(const std::filesystem::path& recording, const ProgressFn& progress = {});

/// Writes a recording atomically: frames go to a hidden temporary folder beside the target, and only
/// commit() moves it under the real name (replacing an older recording there only then). A writer
/// destroyed without commit() removes its temporary folder, so a failed write leaves nothing behind.
/// PNG encoding runs on two background threads (at most a few frames queued), so a producer that
/// renders frames overlaps with the encoding; an encoding error is rethrown by the next call.
class RecordingWriter {
public:
    /// `info.frame_count` is ignored; it is counted from writeFrame() calls.
    RecordingWriter(std::filesystem::path target, RecordingInfo info);
    ~RecordingWriter();
    RecordingWriter(const RecordingWriter&) = delete;
    RecordingWriter& operator=(const RecordingWriter&) = delete;

    /// Appends the next frame (its index must be framesWritten()). Throws InputError on a wrong size
    /// or pixel type.
    void writeFrame(const RgbdFrame& frame);
    /// Writes an extra JSON file into the recording (e.g. truth.json) before commit.
    void writeSideFile(const std::string& name, const std::string& contents);
    int framesWritten() const { return frames_written_; }
    /// Bytes of PNG on disk so far (the disk rate a recording needs).
    std::uint64_t bytesWritten() const { return bytes_written_.load(); }
    /// Writes recording.json and moves the recording into place. Returns the final path.
    std::filesystem::path commit();

private:
    void encodeLoop();
    void drain();  // waits for the queue to empty; rethrows an encoding error

    StagedFolder staged_;  ///< the frames' folder until commit()
    RecordingInfo info_;
    int frames_written_ = 0;

    std::mutex mutex_;
    std::condition_variable changed_;
    std::deque<RgbdFrame> queue_;
    bool stopping_ = false;
    int busy_ = 0;  ///< encoders working on a frame
    std::atomic<std::uint64_t> bytes_written_{0};
    std::exception_ptr error_;
    std::vector<std::thread> encoders_;
};

}  // namespace grasp::rgbd
