// The document model every panel works on: the open project, the open recording, the current frame
// and its cloud, the review camera and the log. Panels hold only their own display state.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "app/log_buffer.h"
#include "db/database.h"
#include "perception/observer.h"
#include "pipeline/recognise_pre_grasp.h"
#include "project/project.h"
#include "render/camera.h"
#include "rgbd/organized_cloud.h"
#include "rgbd/recording.h"

namespace grasp::synth {
class DemonstrationJob;
}

namespace grasp::studio {

class Document {
public:
    /// Opens DIR/project.json and, if it lists any, its first recording that exists.
    /// Throws InputError naming the file and field.
    void openProject(const std::filesystem::path& dir);
    /// Opens a recording by its name in the open project, or by path. Throws InputError.
    void openRecording(const std::string& name_or_path);
    /// Loads frame `index`, clamped to the recording. Throws InputError when the frame is bad.
    void goToFrame(int index);
    void step(int delta) { goToFrame(frame_index_ + delta); }
    /// Advances playback by `dt_s` seconds at the recording's frame rate.
    void advancePlayback(double dt_s);
    void setPlaying(bool playing);

    const std::optional<project::Project>& project() const { return project_; }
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

    /// Starts rendering a virtual Kinect demonstration (`generator` as in project.json) into the
    /// open project under a free name based on `name`. Throws InputError for bad options.
    void startGeneration(const std::string& name, const nlohmann::json& generator);
    /// Renders the next frame of a running generation; when it is done, adds the recording to the
    /// project and opens it. Errors end the generation and go to the log.
    void stepGeneration();
    void cancelGeneration();
    bool generating() const { return generation_ != nullptr; }
    std::pair<int, int> generationProgress() const;
    const std::string& generationName() const { return generation_name_; }

    /// Opens the hand-pose database (the project's when a project is opened and it exists).
    /// Throws InputError when the file is not one of ours.
    void openDatabase(const std::filesystem::path& path);
    db::Database* database() { return database_ ? &*database_ : nullptr; }
    /// Changes whenever the database's samples or labels change, so views know when to reload.
    std::uint64_t databaseRevision() const { return database_revision_; }
    /// Label edits go through the database's history, which undo and redo walk.
    void relabelSample(std::int64_t id, const std::string& label);
    void setSampleStatus(std::int64_t id, db::SampleStatus status);
    void undoLabel();
    void redoLabel();

    /// Runs the observation (hand track, stages, contact candidates) on the open recording and, when
    /// a database is open, recognises the pre-grasp type. The result stays with the recording.
    /// `reference_frame` < 0 picks it automatically. Errors go to the log.
    void observeRecording(int reference_frame = -1);
    const std::optional<perception::Observation>& observation() const { return observation_; }
    const std::optional<pipeline::PreGraspRecognition>& recognition() const { return recognition_; }
    /// Adds the recognised ROI to the database with `label` (its approach group from the observation).
    void addRoiToDatabase(const std::string& label);

    Document();
    ~Document();

    render::OrbitCamera camera;
    /// The panel the next frame focuses ("3d", "timeline", "info", "log"); cleared once done.
    std::string focus_request;
    LogBuffer log;

private:
    void frameCamera();

    std::optional<project::Project> project_;
    std::unique_ptr<rgbd::RecordingReader> recording_;
    std::string recording_name_;
    int frame_index_ = -1;
    std::optional<rgbd::RgbdFrame> frame_;
    rgbd::OrganizedCloud cloud_W_;
    std::uint64_t frame_revision_ = 0;
    bool playing_ = false;
    double play_clock_s_ = 0.0;

    std::optional<perception::Observation> observation_;
    std::optional<pipeline::PreGraspRecognition> recognition_;
    std::optional<db::Database> database_;
    std::uint64_t database_revision_ = 0;

    std::unique_ptr<synth::DemonstrationJob> generation_;
    std::string generation_name_;
    nlohmann::json generation_spec_;
};

}  // namespace grasp::studio
