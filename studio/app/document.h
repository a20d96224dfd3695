// The document the studio works on: the open project and the sessions that hold what is done with
// it, each handed to the panels that use it (style.md, rule 5):
//   playback     the open recording, its current frame and cloud, playback
//   observation  the recording's observation (hand, stages, candidates, object, type, hand model)
//   grasp        the mapping with its undoable settings, HIRO's plan, dispatch
//   database     the hand-pose database: label edits, undo, evaluation
// The document opens projects and recordings and keeps the sessions consistent: another recording
// drops the observation and the grasp made on the last one; a new observation makes the grasp stale.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>
#include <utility>

#include <nlohmann/json.hpp>

#include "app/capture_session.h"
#include "app/database_session.h"
#include "app/grasp_session.h"
#include "app/log_buffer.h"
#include "app/observation_session.h"
#include "app/playback_session.h"
#include "project/project.h"
#include "render/camera.h"

namespace grasp::synth {
class DemonstrationJob;
}

namespace grasp::studio {

class Document {
public:
    Document();
    ~Document();

    LogBuffer log;  // first: the sessions log into it
    PlaybackSession playback{log};
    ObservationSession observation{log};
    GraspSession grasp{log, observation};
    DatabaseSession database{log};
    CaptureSession capture{log};
    render::OrbitCamera camera;
    /// The panel the next frame focuses ("3d", "timeline", "info", "log"); cleared once done.
    std::string focus_request;
    bool show_help = false;  ///< the shortcut overlay (F1)

    /// Opens DIR/project.json, its database where it exists and, if it lists any, its first recording
    /// that exists. Throws InputError naming the file and field.
    void openProject(const std::filesystem::path& dir);
    const std::optional<project::Project>& project() const { return project_; }
    /// Opens a recording by its name in the open project, or by path. Throws InputError.
    void openRecording(const std::string& name_or_path);
    /// Opens the hand-pose database. Throws InputError when the file is not one of ours.
    void openDatabase(const std::filesystem::path& path) { database.open(path); }

    /// Observes the open recording (ObservationSession::start with its database); `reference_frame`
    /// < 0 picks it automatically, `approach_end` >= 0 is the operator's.
    void startObservation(int reference_frame = -1, int approach_end = -1);
    /// startObservation, then waits for it (headless scripts, tests).
    void observeRecording(int reference_frame = -1, int approach_end = -1);
    /// Adds the recognised ROI to the database with `label`.
    void addRoiToDatabase(const std::string& label) { observation.addRoiTo(database, label); }

    /// Starts recording `source` (ros, freenect, openni2, replay:REC) into the open project as
    /// recordings/NAME (a free name based on `name`), at most `max_frames` (< 1: until stopped); the
    /// new recording is added to the project and opened when it is whole. Throws InputError.
    void startRecording(const std::string& source, const std::string& name, int max_frames);
    /// The same for a recording made elsewhere (a bag, a TUM folder, a PCD sequence), read as fast as it goes.
    void startImport(const std::string& path, const std::string& name);
    /// Calibrates the open recording's camera pose from a board file, off the UI thread; the
    /// recording is read again once its recording.json has the pose.
    /// Goes to a stage mark of the observation (markFrame). Throws InputError.
    void jumpToMark(const std::string& mark);
    /// A relative `board` is looked for in the project's folder, then under assets/ (boards/...).
    void startCalibration(const std::string& board);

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

    /// Takes the results of finished background work (observation, ros dispatch, evaluation); the UI
    /// calls it every frame.
    void pollTasks();
    /// Waits for the background work running now, then polls.
    void waitForTasks();

    /// Aims the review camera at the work area, as when a recording opens.
    void frameCamera();

private:
    /// `name`, or name_2, name_3 ... where the project has it already. Throws InputError for a name
    /// that is not one plain folder name.
    std::string freeRecordingName(const std::string& name) const;
    std::filesystem::path findBoard(const std::string& board) const;

    void updateDispatchDir();

    std::optional<project::Project> project_;
    std::unique_ptr<synth::DemonstrationJob> generation_;
    std::string generation_name_;
    nlohmann::json generation_spec_;
};

}  // namespace grasp::studio
