#include "app/playback_session.h"

#include <algorithm>

#include "core/json_fields.h"

namespace fs = std::filesystem;

namespace grasp::studio {

void PlaybackSession::open(const fs::path& path, const std::string& name) {
    auto reader = std::make_unique<rgbd::RecordingReader>(path);
    recording_ = std::move(reader);
    recording_name_ = name;
    readTruthDistances(path);
    playing_ = false;
    frame_index_ = -1;
    log_.info("opened recording '" + name + "': " + std::to_string(recording_->frameCount()) + " frames, source " +
              recording_->info().source);
    goToFrame(0);
}

void PlaybackSession::close() {
    recording_.reset();
    recording_name_.clear();
    truth_distances_.clear();
    frame_.reset();
    frame_index_ = -1;
    playing_ = false;
    ++frame_revision_;
}

void PlaybackSession::readTruthDistances(const fs::path& path) {
    truth_distances_.clear();
    const fs::path truth = path / "truth.json";
    if (!fs::exists(truth)) return;
    // Only for the plot beside the observation's: a truth without the field leaves it empty.
    try {
        for (const auto& d : readJsonFile(truth).value("hand_object_distance_m", nlohmann::json::array()))
            truth_distances_.emplace_back(d.at(0).get<int>(), d.at(1).get<double>());
    } catch (const std::exception& e) {
        truth_distances_.clear();
        log_.warning(truth.string() + ": hand_object_distance_m unreadable (" + e.what() + "); no truth in the plot");
    }
}

void PlaybackSession::goToFrame(int index) {
    if (!recording_) return;
    index = std::clamp(index, 0, recording_->frameCount() - 1);
    if (index == frame_index_ && frame_) return;
    rgbd::RgbdFrame f = recording_->readFrame(index);
    const auto& info = recording_->info();
    cloud_W_ = rgbd::depthToCloudW(f.depth_mm, info.intrinsics, info.depth_unit_m, info.X_WC);
    frame_ = std::move(f);
    frame_index_ = index;
    ++frame_revision_;
}

void PlaybackSession::setPlaying(bool playing) {
    playing_ = playing && recording_ != nullptr;
    play_clock_s_ = 0.0;
}

void PlaybackSession::advance(double dt_s) {
    if (!playing_ || !recording_) return;
    play_clock_s_ += dt_s;
    const double period = 1.0 / recording_->info().fps;
    int steps = 0;
    while (play_clock_s_ >= period) {
        play_clock_s_ -= period;
        ++steps;
    }
    if (steps == 0) return;
    if (frame_index_ + steps >= recording_->frameCount()) {
        goToFrame(recording_->frameCount() - 1);
        playing_ = false;  // stop at the end rather than loop: the operator reviews the final grasp
        return;
    }
    goToFrame(frame_index_ + steps);
}

}  // namespace grasp::studio
