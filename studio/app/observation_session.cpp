#include "app/observation_session.h"

#include <algorithm>

#include "core/errors.h"
#include "pipeline/recognise_pre_grasp.h"

namespace fs = std::filesystem;

namespace grasp::studio {

ObservationSession::~ObservationSession() = default;  // the task's destructor cancels it and waits

void ObservationSession::start(const PlaybackSession& playback, DatabaseSession& database, int reference_frame,
                               int approach_end) {
    if (!playback.recording()) {
        log_.warning("open a recording to observe it");
        return;
    }
    const fs::path recording = playback.recording()->path();
    const std::string name = playback.recordingName();
    if (task_) {
        log_.warning("already observing '" + task_->what() + "'");
        return;
    }
    pipeline::DemonstrationOptions options;
    options.observe.scene.work_area = work_area_;
    if (reference_frame >= 0) options.observe.reference_frame = reference_frame;
    if (approach_end >= 0) options.observe.approach_end_frame = approach_end;
    // The recogniser is built here, from the database the panels share; the worker only reads it.
    std::shared_ptr<const handpose::Recogniser> recogniser;
    if (database.database()) {
        try {
            recogniser = std::make_shared<const handpose::Recogniser>(
                pipeline::buildRecogniser(*database.database(), options.recognition));
        } catch (const InputError& e) {
            log_.error(e.what());
        }
    }
    // Only copies go to the worker: it reads the recording through a reader of its own.
    task_ = std::make_unique<BackgroundTask<Run>>(
        name, [recording, name, options, recogniser](const BackgroundTask<Run>::Progress& progress) {
            const rgbd::RecordingReader reader(recording, rgbd::FrameCaching::Keep);
            return Run{recording, name, pipeline::observeDemonstration(reader, options, recogniser.get(), progress)};
        });
}

std::pair<int, int> ObservationSession::progress() const {
    return task_ ? task_->progress() : std::pair<int, int>{0, 0};
}

void ObservationSession::cancel() {
    if (task_) task_->cancel();
}

void ObservationSession::drop() {
    if (task_) log_.warning("observation of '" + task_->what() + "' cancelled");
    task_.reset();  // cancels and waits
}

void ObservationSession::wait() const {
    if (task_) task_->wait();
}

bool ObservationSession::poll() {
    if (!task_ || !task_->done()) return false;
    const auto task = std::move(task_);
    try {
        Run run = task->take();
        if (task->cancelled()) {
            log_.warning("observation of '" + task->what() + "' cancelled");
            return false;
        }
        apply(std::move(run));
        return true;
    } catch (const InputError& e) {
        log_.error(e.what());
        return false;
    }
}

void ObservationSession::apply(Run run) {
    result_ = std::move(run.result);
    result_recording_ = run.recording;
    const perception::Observation& o = result_->observation;
    if (!result_->ok()) {
        log_.warning(o.message);
        return;
    }
    log_.info("observed '" + run.name + "': reference frame " + std::to_string(o.reference_frame) +
              ", approach ends at frame " + std::to_string(o.approach_end_frame) + ", " +
              std::to_string(o.contact_count) + " contact candidates");
    for (const pipeline::ObservationNote& note : result_->notes) {
        if (note.kind == pipeline::ObservationNote::Kind::Warning) log_.warning(note.text);
        else log_.info(note.text);
    }
}

void ObservationSession::addRoiTo(DatabaseSession& database, const std::string& label) {
    const pipeline::PreGraspRecognition* recognised = recognition();
    if (!database.database() || !recognised) return;
    const std::string& group = result_->observation.approach_group;
    db::NewSample sample;
    sample.label = label;
    sample.group = group.empty() ? handpose::ApproachGroup::None : handpose::parseApproachGroup(group);
    sample.source = db::SampleSource::fromRecording(result_recording_.string(), recognised->frame, recognised->roi);
    sample.binary = recognised->binary;
    const std::int64_t id = database.add(sample);
    log_.info("added the ROI of frame " + std::to_string(recognised->frame) + " as sample " + std::to_string(id) +
              " with label " + label);
}

std::vector<int> stageMarks(const perception::Observation* o) {
    if (!o || o->status != perception::ObservationStatus::Ok) return {};
    std::vector<int> marks;
    for (int f : {o->reference_frame, o->approach_end_frame, o->final_begin, o->final_end})
        if (f >= 0) marks.push_back(f);
    std::sort(marks.begin(), marks.end());
    marks.erase(std::unique(marks.begin(), marks.end()), marks.end());
    return marks;
}

std::optional<int> markFrame(const perception::Observation* o, const std::string& mark, int here) {
    const std::vector<int> marks = stageMarks(o);
    int to = -1;
    if (mark == "reference") {
        to = marks.empty() ? -1 : o->reference_frame;
    } else if (mark == "approach_end") {
        to = marks.empty() ? -1 : o->approach_end_frame;
    } else if (mark == "final_grasp") {
        to = marks.empty() ? -1 : o->final_begin;
    } else if (mark == "next") {
        const auto it = std::upper_bound(marks.begin(), marks.end(), here);
        to = it == marks.end() ? -1 : *it;
    } else if (mark == "previous") {
        const auto it = std::lower_bound(marks.begin(), marks.end(), here);
        to = it == marks.begin() ? -1 : *(it - 1);
    } else {
        throw InputError("mark '" + mark + "' is not one of reference, approach_end, final_grasp, next, previous");
    }
    if (to < 0) return std::nullopt;
    return to;
}

}  // namespace grasp::studio
