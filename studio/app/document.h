// The document model every panel works on: the open project, the open recording, the current frame
// and its cloud, the observation, the mapped grasp and its plan, the review camera and the log.
// Panels hold only their own display state. The grasp half (mapping, plan, dispatch) is implemented
// in document_grasp.cpp.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/background_task.h"
#include "app/log_buffer.h"
#include "db/database.h"
#include "grasp/mapping.h"
#include "perception/object_pose.h"
#include "perception/observer.h"
#include "perception/hand_model_approach.h"
#include "pipeline/observe_demonstration.h"
#include "pipeline/recognise_pre_grasp.h"
#include "project/project.h"
#include "render/camera.h"
#include "rgbd/organized_cloud.h"
#include "rgbd/recording.h"
#include "robot/hiro_model.h"
#include "robot/plan.h"

namespace grasp::synth {
class DemonstrationJob;
}

namespace grasp::studio {

/// What the operator sets on top of the observation when mapping it; every change is one undoable
/// edit (Document::editMapping).
struct MappingSettings {
    int human_type_override = 0;  ///< 1..9, or 0: the recognised type
    /// The target frame moved along its own x, y, z axes (millimetres); C1 and C2 move with it, the
    /// approach frame stays where the hand was.
    Eigen::Vector3d target_nudge_mm = Eigen::Vector3d::Zero();
    grasping::MappingMode mode = grasping::MappingMode::Paper;
    bool operator==(const MappingSettings& o) const {
        return human_type_override == o.human_type_override && target_nudge_mm == o.target_nudge_mm && mode == o.mode;
    }
    bool operator!=(const MappingSettings& o) const { return !(*this == o); }
};

/// One line of the dispatch log: what was sent where, and what came back.
struct DispatchRecord {
    std::string target;  ///< "sim", "file:DIR" or "ros"
    bool sent = false;   ///< false: refused or failed, nothing went out (sim: the simulated grasp failed)
    std::string message;
    std::vector<std::string> details;  ///< the report's further lines (each point, the hand's widths), for the log
};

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

    /// Starts the observation (hand track, stages, contact candidates, the object's marker) of the
    /// open recording off the UI thread; pollTasks() takes its result and, when a database is open,
    /// recognises the pre-grasp type. The result stays with the recording; opening another one
    /// cancels it. `reference_frame` < 0 picks it automatically; `approach_end` >= 0 is the
    /// operator's approach end instead of the hand-object distance rule's. Errors go to the log.
    void startObservation(int reference_frame = -1, int approach_end = -1);
    bool observing() const;
    std::pair<int, int> observationProgress() const;  ///< frames observed, of all; {0, 0} when idle
    void cancelObservation();
    /// startObservation, then waits for it (headless scripts, tests).
    void observeRecording(int reference_frame = -1, int approach_end = -1);
    /// Takes the results of finished background work (observation, ros dispatch); the UI calls it
    /// every frame.
    void pollTasks();
    /// Waits for the background work running now, then polls.
    void waitForTasks();
    /// The open recording's observation and what came with it; null before one was made.
    const pipeline::DemonstrationObservation* observed() const { return observed_ ? &*observed_ : nullptr; }
    const perception::Observation* observation() const { return observed_ ? &observed_->observation : nullptr; }
    const pipeline::PreGraspRecognition* recognition() const {
        return observed_ && observed_->recognition ? &*observed_->recognition : nullptr;
    }
    /// The recognised type's hand model fitted to the observation (whether its approach end was taken or not).
    const perception::HandModelApproach* handModel() const {
        return observed_ && observed_->hand_model ? &*observed_->hand_model : nullptr;
    }
    /// A synthetic recording's true hand-object distance per frame ([frame, metres], truth.json's
    /// hand_object_distance_m), for comparing with the observation's; empty for a real recording.
    const std::vector<std::pair<int, double>>& truthDistances() const { return truth_distances_; }
    /// The object's pose from its marker in the observation's hand-free frames; none when no marker
    /// was seen (the mapping then has no object for the planner and sim).
    const perception::ObjectPose* objectPose() const {
        return observed_ && observed_->object_pose ? &*observed_->object_pose : nullptr;
    }
    /// Adds the recognised ROI to the database with `label` (its approach group from the observation).
    void addRoiToDatabase(const std::string& label);

    // --- Mapping (paper IV.A) -------------------------------------------------------------------
    /// Maps the observation with the current settings (Table I; the recognised or overridden type).
    /// An observation with no result, no type or no line gives no mapping; the reason goes to the log
    /// and mappingReason(). Clears the plan.
    void mapObservation();
    const std::optional<grasping::GraspMapping>& mapping() const { return mapping_; }
    const std::string& mappingReason() const { return mapping_reason_; }
    const MappingSettings& mappingSettings() const { return mapping_settings_; }
    /// The human type mapping uses: the override, else the recognised one, else 0.
    int mappingHumanType() const;
    /// One undoable edit of the settings (`what` names it in the log); maps again when mapped before.
    void editMapping(const MappingSettings& settings, const std::string& what);
    void setHumanTypeOverride(int human_type);        ///< 1..9, or 0 for the recognised type
    void nudgeTarget(int axis, double step_mm);       ///< axis 0, 1, 2: x, y, z of the target frame
    void setMappingMode(grasping::MappingMode mode);
    void undoMapping();
    void redoMapping();
    bool canUndoMapping() const { return !mapping_undo_.empty(); }
    bool canRedoMapping() const { return !mapping_redo_.empty(); }

    // --- Plan and dispatch (paper IV.B) ---------------------------------------------------------
    /// Plans the mapped grasp for HIRO (arm auto, left or right), over the observed table plane.
    /// No plan when no arm reaches (planReason() and the log say why); an unsafe plan is kept, shown
    /// with its failed checks, and refused by dispatch.
    void planMapped(robot::ArmChoice arm);
    const std::optional<robot::Plan>& plan() const { return plan_; }
    const std::string& planReason() const { return plan_reason_; }
    const std::vector<robot::ArmAttempt>& planAttempts() const { return plan_attempts_; }
    /// HIRO's model, loaded by the first plan; null before (or when it failed to load).
    const robot::HiroModel* robotModel() const { return robot_model_ ? &*robot_model_ : nullptr; }
    /// Plan playback: the time along the plan at which the 3D view poses HIRO (s), separate from the
    /// recording's timeline.
    double planTime() const { return plan_time_s_; }
    void setPlanTime(double t_s);
    bool planPlaying() const { return plan_playing_; }
    void setPlanPlaying(bool playing);
    void advancePlanPlayback(double dt_s);
    /// Sends the plan to `target` ("sim", "file:DIR" or "ros"); the studio asks for confirmation
    /// before anything but sim. Unsafe plans are refused for every target but sim. The outcome goes
    /// to dispatchLog() and the log: at once, but for ros, which runs off the UI thread (it waits
    /// seconds for the master and the controller) and lands with pollTasks().
    void dispatchPlan(const std::string& target);
    bool dispatching() const;  ///< a ros dispatch is under way
    const std::vector<DispatchRecord>& dispatchLog() const { return dispatch_log_; }
    /// The folder file: dispatch writes to by default: the project's dispatch/<recording>, or
    /// dispatch/<recording> in the working directory when no project is open.
    std::filesystem::path defaultDispatchDir() const;

    Document();
    ~Document();

    render::OrbitCamera camera;
    /// Aims the review camera at the work area, as when a recording opens.
    void frameCamera();
    /// The panel the next frame focuses ("3d", "timeline", "info", "log"); cleared once done.
    std::string focus_request;
    LogBuffer log;

private:
    void applyObservation(pipeline::DemonstrationObservation outcome);
    void dropTasks();
    void finishDispatch(DispatchRecord record);
    void resetPlan();
    void resetGrasp(bool keep_settings);
    void applyMappingSettings(const MappingSettings& settings);

    std::optional<project::Project> project_;
    std::unique_ptr<rgbd::RecordingReader> recording_;
    std::vector<std::pair<int, double>> truth_distances_;
    std::string recording_name_;
    int frame_index_ = -1;
    std::optional<rgbd::RgbdFrame> frame_;
    rgbd::OrganizedCloud cloud_W_;
    std::uint64_t frame_revision_ = 0;
    bool playing_ = false;
    double play_clock_s_ = 0.0;

    std::optional<pipeline::DemonstrationObservation> observed_;
    std::optional<db::Database> database_;
    std::uint64_t database_revision_ = 0;

    std::optional<grasping::GraspMapping> mapping_;
    std::string mapping_reason_;
    MappingSettings mapping_settings_;
    std::vector<std::pair<MappingSettings, std::string>> mapping_undo_, mapping_redo_;  ///< settings before / after, what
    std::optional<robot::HiroModel> robot_model_;
    std::optional<robot::Plan> plan_;
    std::string plan_reason_;
    std::vector<robot::ArmAttempt> plan_attempts_;
    double plan_time_s_ = 0.0;
    bool plan_playing_ = false;
    std::vector<DispatchRecord> dispatch_log_;

    std::unique_ptr<BackgroundTask<pipeline::DemonstrationObservation>> observing_;
    std::unique_ptr<BackgroundTask<DispatchRecord>> dispatching_;

    std::unique_ptr<synth::DemonstrationJob> generation_;
    std::string generation_name_;
    nlohmann::json generation_spec_;
};

}  // namespace grasp::studio
