// The open recording's observation (pipeline::observeDemonstration: the hand's track, stages and
// contact candidates, the object's pose, the pre-grasp type and the hand model), run off the UI
// thread with progress and cancel, and what the operator does with it in the database.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>
#include <utility>

#include "app/background_task.h"
#include "app/database_session.h"
#include "app/log_buffer.h"
#include "app/playback_session.h"
#include "pipeline/observe_demonstration.h"
#include "project/project.h"

namespace grasp::studio {

class ObservationSession {
public:
    explicit ObservationSession(LogBuffer& log) : log_(log) {}
    ~ObservationSession();

    /// The work area observations use (the open project's; the built-in one without a project).
    void setWorkArea(const project::WorkArea& area) { work_area_ = area; }

    /// Starts observing the recording open in `playback` off the UI thread; with a database open in
    /// `database`, the pre-grasp type is recognised too (the recogniser is built here, from the
    /// database as it is now). `reference_frame` < 0 picks it automatically; `approach_end` >= 0 is
    /// the operator's approach end instead of the distance rule's. poll() takes the result.
    void start(const PlaybackSession& playback, DatabaseSession& database, int reference_frame = -1,
               int approach_end = -1);
    bool running() const { return task_ != nullptr; }
    std::pair<int, int> progress() const;  ///< frames observed, of all; {0, 0} when idle
    void cancel();
    /// Cancels a running observation and waits for it (another recording is opened): what it would
    /// find belongs to the recording it was started on.
    void drop();
    /// Takes a finished observation; returns whether a new result replaced the last (the grasp made
    /// on the last one is then stale). A refused run (a frame the operator chose that does not fit,
    /// one that will not read) loses nothing: the last result stays, and the error goes to the log.
    bool poll();
    void wait() const;
    /// Forgets the result (another recording is open).
    void clear() { result_.reset(); }

    /// The last result and its parts; null before one was made.
    const pipeline::DemonstrationObservation* result() const { return result_ ? &*result_ : nullptr; }
    const perception::Observation* observation() const { return result_ ? &result_->observation : nullptr; }
    const pipeline::PreGraspRecognition* recognition() const {
        return result_ && result_->recognition ? &*result_->recognition : nullptr;
    }
    /// The recognised type's hand model fitted to the observation (whether its approach end was taken or not).
    const perception::HandModelApproach* handModel() const {
        return result_ && result_->hand_model ? &*result_->hand_model : nullptr;
    }
    /// The object's pose from its marker in the hand-free frames; null when no marker was seen (the
    /// mapping then has no object for the planner and sim).
    const perception::ObjectPose* objectPose() const {
        return result_ && result_->object_pose ? &*result_->object_pose : nullptr;
    }
    /// The recording the result is of.
    const std::filesystem::path& recordingPath() const { return result_recording_; }

    /// Adds the recognised ROI to `database` with `label` (its approach group from the observation).
    void addRoiTo(DatabaseSession& database, const std::string& label);

private:
    struct Run {
        std::filesystem::path recording;
        std::string name;
        pipeline::DemonstrationObservation result;
    };
    void apply(Run run);

    LogBuffer& log_;
    project::WorkArea work_area_;
    std::unique_ptr<BackgroundTask<Run>> task_;
    std::optional<pipeline::DemonstrationObservation> result_;
    std::filesystem::path result_recording_;
};

/// An observation's stage marks on the timeline, ascending and once each: the reference frame, the
/// approach end, the final grasp stage's first and last frames. Empty without a whole observation.
std::vector<int> stageMarks(const perception::Observation* o);
/// The frame of the mark named "reference", "approach_end", "final_grasp" (its first frame), or the
/// "next" or "previous" one from frame `here`; none where the observation has no such mark (or none
/// further that way). Throws InputError for a name that is none of these.
std::optional<int> markFrame(const perception::Observation* o, const std::string& mark, int here);

}  // namespace grasp::studio
