// The open recording and its playback: the current frame, its cloud in W, the play clock, and a
// synthetic recording's true hand-object distance for the plots.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "app/log_buffer.h"
#include "rgbd/organized_cloud.h"
#include "rgbd/recording.h"

namespace grasp::studio {

class PlaybackSession {
public:
    explicit PlaybackSession(LogBuffer& log) : log_(log) {}

    /// Opens the recording folder `path` under `name` at frame 0. Throws InputError when it is not a
    /// recording; the open one stays then.
    void open(const std::filesystem::path& path, const std::string& name);
    void close();

    /// Loads frame `index`, clamped to the recording. Throws InputError when the frame is bad.
    void goToFrame(int index);
    void step(int delta) { goToFrame(frame_index_ + delta); }
    /// Advances playback by `dt_s` seconds at the recording's frame rate; stops at the last frame.
    void advance(double dt_s);
    void setPlaying(bool playing);

    const rgbd::RecordingReader* recording() const { return recording_.get(); }
    const std::string& recordingName() const { return recording_name_; }
    int frameIndex() const { return frame_index_; }
    int frameCount() const { return recording_ ? recording_->frameCount() : 0; }
    bool playing() const { return playing_; }
    /// The current frame (colour, depth) and its cloud in W; empty before a recording is open.
    const std::optional<rgbd::RgbdFrame>& frame() const { return frame_; }
    const rgbd::OrganizedCloud& cloudW() const { return cloud_W_; }
    /// Changes whenever the current frame's data changes, so views know when to re-upload.
    std::uint64_t frameRevision() const { return frame_revision_; }
    /// A synthetic recording's true hand-object distance per frame ([frame, metres], truth.json's
    /// hand_object_distance_m), for comparing with the observation's; empty for a real recording.
    const std::vector<std::pair<int, double>>& truthDistances() const { return truth_distances_; }

private:
    void readTruthDistances(const std::filesystem::path& path);

    LogBuffer& log_;
    std::unique_ptr<rgbd::RecordingReader> recording_;
    std::string recording_name_;
    std::vector<std::pair<int, double>> truth_distances_;
    int frame_index_ = -1;
    std::optional<rgbd::RgbdFrame> frame_;
    rgbd::OrganizedCloud cloud_W_;
    std::uint64_t frame_revision_ = 0;
    bool playing_ = false;
    double play_clock_s_ = 0.0;
};

}  // namespace grasp::studio
