#include "app/document.h"

#include <algorithm>
#include <cstdlib>

#include "core/errors.h"
#include "core/format.h"
#include "core/json_fields.h"
#include "db/import_export.h"
#include "pipeline/recognise_pre_grasp.h"
#include "synth/demonstration.h"

namespace fs = std::filesystem;

namespace grasp::studio {

Document::Document() = default;
Document::~Document() = default;  // the tasks' destructors cancel them and wait

void Document::openProject(const fs::path& dir) {
    project::Project p = project::Project::load(dir);
    log.info("opened project '" + p.name + "' (" + std::to_string(p.recordings.size()) + " recordings)");
    project_ = std::move(p);
    dropTasks();
    recording_.reset();
    recording_name_.clear();
    frame_.reset();
    frame_index_ = -1;
    ++frame_revision_;
    if (fs::exists(project_->database)) {
        try {
            openDatabase(project_->database);
        } catch (const InputError& e) {
            log.error(e.what());
        }
    }
    for (const auto& entry : project_->recordings) {
        if (fs::exists(entry.path / "recording.json")) {
            openRecording(entry.name);
            return;
        }
    }
    if (!project_->recordings.empty())
        log.warning("none of the project's recordings exists yet; run: grasp-studio prepare " + project_->dir.string());
}

void Document::openRecording(const std::string& name_or_path) {
    fs::path path = name_or_path;
    std::string name = fs::path(name_or_path).filename().string();
    if (project_) {
        if (const auto* entry = project_->find(name_or_path)) {
            path = entry->path;
            name = entry->name;
        }
    }
    auto reader = std::make_unique<rgbd::RecordingReader>(path);
    dropTasks();
    recording_ = std::move(reader);
    recording_name_ = name;
    truth_distances_.clear();
    if (const fs::path truth = path / "truth.json"; fs::exists(truth)) {
        // Only for the plot beside the observation's: a truth without the field leaves it empty.
        try {
            for (const auto& d : readJsonFile(truth).value("hand_object_distance_m", nlohmann::json::array()))
                truth_distances_.emplace_back(d.at(0).get<int>(), d.at(1).get<double>());
        } catch (const std::exception& e) {
            truth_distances_.clear();
            log.warning(truth.string() + ": hand_object_distance_m unreadable (" + e.what() + "); no truth in the plot");
        }
    }
    observed_.reset();
    resetGrasp(false);
    playing_ = false;
    frame_index_ = -1;
    log.info("opened recording '" + name + "': " + std::to_string(recording_->frameCount()) + " frames, source " +
             recording_->info().source);
    goToFrame(0);
    frameCamera();
}

void Document::goToFrame(int index) {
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

void Document::setPlaying(bool playing) {
    playing_ = playing && recording_ != nullptr;
    play_clock_s_ = 0.0;
}

void Document::advancePlayback(double dt_s) {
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

void Document::frameCamera() {
    // Aim at the work area's centre, seen from behind and beside the robot's right shoulder.
    const project::WorkArea area = project_ ? project_->work_area : project::WorkArea{};
    camera.target_W = 0.5 * (area.min_W + area.max_W);
    camera.target_W.z() = area.min_W.z() + 0.1;
    camera.distance_m = 1.6;
    camera.yaw_deg = 205.0;
    camera.pitch_deg = 38.0;
}

}  // namespace grasp::studio

namespace grasp::studio {

void Document::startGeneration(const std::string& name, const nlohmann::json& generator) {
    if (!project_) throw InputError("open a project first: demonstrations are generated into it");
    if (generation_) throw InputError("a demonstration is being generated already");
    std::string free_name = name;
    for (int n = 2; project_->find(free_name) || fs::exists(project_->dir / "recordings" / free_name); ++n)
        free_name = name + "_" + std::to_string(n);
    const synth::DemoOptions options =
        synth::demoOptionsFromJson(generator, (project_->dir / "project.json").string(), "generator");
    generation_ = std::make_unique<synth::DemonstrationJob>(options, project_->dir / "recordings" / free_name);
    generation_name_ = free_name;
    generation_spec_ = generator;
    log.info("generating '" + free_name + "': " + generator.dump());
}

void Document::stepGeneration() {
    if (!generation_) return;
    try {
        generation_->step();
        if (!generation_->done()) return;
        const nlohmann::json truth = generation_->finish();
        generation_.reset();
        project_->addRecording(generation_name_, "recordings/" + generation_name_, generation_spec_);
        log.info("generated '" + generation_name_ + "': approach ends at frame " +
                 std::to_string(truth.value("approach_end_frame", -1)));
        openRecording(generation_name_);
    } catch (const InputError& e) {
        generation_.reset();
        log.error(std::string("generating '") + generation_name_ + "' failed: " + e.what());
    }
}

void Document::cancelGeneration() {
    if (!generation_) return;
    generation_.reset();  // the job's writer removes its partial folder
    log.warning("generation of '" + generation_name_ + "' cancelled");
}

std::pair<int, int> Document::generationProgress() const {
    if (!generation_) return {0, 0};
    return {generation_->framesDone(), generation_->frameCount()};
}

}  // namespace grasp::studio

namespace grasp::studio {
namespace {
std::string who() {
    for (const char* var : {"GRASP_USER", "USER", "LOGNAME"})
        if (const char* v = std::getenv(var); v && *v) return v;
    return "studio";
}
}  // namespace

void Document::openDatabase(const fs::path& path) {
    database_.emplace(db::Database::open(path));
    ++database_revision_;
    log.info("opened hand-pose database " + path.filename().string() + " (" +
             std::to_string(database_->samples({}).size()) + " samples)");
}

void Document::relabelSample(std::int64_t id, const std::string& label) {
    if (!database_) return;
    const db::LabelChange change = database_->relabel(id, label, who());
    ++database_revision_;
    if (change.history_id) log.info("sample " + std::to_string(id) + ": label " + change.old_label + " -> " + label);
}

void Document::setSampleStatus(std::int64_t id, db::SampleStatus status) {
    if (!database_) return;
    database_->setStatus(id, status);
    ++database_revision_;
    log.info("sample " + std::to_string(id) + (status == db::SampleStatus::Rejected ? " rejected" : " restored"));
}

void Document::undoLabel() {
    if (!database_) return;
    if (const auto change = database_->undo()) {
        ++database_revision_;
        log.info("undo: sample " + std::to_string(change->sample_id) + " back to " + change->old_label);
    } else {
        log.warning("nothing to undo");
    }
}

void Document::redoLabel() {
    if (!database_) return;
    if (const auto change = database_->redo()) {
        ++database_revision_;
        log.info("redo: sample " + std::to_string(change->sample_id) + " to " + change->new_label);
    } else {
        log.warning("nothing to redo");
    }
}

}  // namespace grasp::studio

namespace grasp::studio {

void Document::startObservation(int reference_frame, int approach_end) {
    if (!recording_) {
        log.warning("open a recording to observe it");
        return;
    }
    if (observing_) {
        log.warning("already observing '" + recording_name_ + "'");
        return;
    }
    pipeline::DemonstrationOptions options;
    if (project_) options.observe.scene.work_area = project_->work_area;
    if (reference_frame >= 0) options.observe.reference_frame = reference_frame;
    if (approach_end >= 0) options.observe.approach_end_frame = approach_end;
    // The recogniser is built here, from the database the panels share; the worker only reads it.
    std::shared_ptr<const handpose::Recogniser> recogniser;
    if (database_) {
        try {
            recogniser = std::make_shared<const handpose::Recogniser>(pipeline::buildRecogniser(*database_, options.recognition));
        } catch (const InputError& e) {
            log.error(e.what());
        }
    }
    const fs::path path = recording_->path();
    // Only copies go to the worker: it reads the recording through a reader of its own.
    observing_ = std::make_unique<BackgroundTask<pipeline::DemonstrationObservation>>(
        recording_name_,
        [path, options, recogniser](const BackgroundTask<pipeline::DemonstrationObservation>::Progress& progress) {
            const rgbd::RecordingReader reader(path, rgbd::FrameCaching::Keep);
            return pipeline::observeDemonstration(reader, options, recogniser.get(), progress);
        });
}

bool Document::observing() const { return observing_ != nullptr; }

std::pair<int, int> Document::observationProgress() const {
    return observing_ ? observing_->progress() : std::pair<int, int>{0, 0};
}

void Document::cancelObservation() {
    if (observing_) observing_->cancel();
}

void Document::observeRecording(int reference_frame, int approach_end) {
    startObservation(reference_frame, approach_end);
    waitForTasks();
}

void Document::pollTasks() {
    if (observing_ && observing_->done()) {
        const auto task = std::move(observing_);
        try {
            pipeline::DemonstrationObservation outcome = task->take();
            if (task->cancelled()) log.warning("observation of '" + task->what() + "' cancelled");
            else applyObservation(std::move(outcome));
        } catch (const InputError& e) {
            // A refused run (a frame the operator chose that does not fit, a frame that will not
            // read) loses nothing: what the last run found, and the edits made on it, stay.
            log.error(e.what());
        }
    }
    if (dispatching_ && dispatching_->done()) {
        const auto task = std::move(dispatching_);
        finishDispatch(task->take());
    }
}

void Document::waitForTasks() {
    if (observing_) observing_->wait();
    if (dispatching_) dispatching_->wait();
    pollTasks();
}

void Document::dropTasks() {
    // What a running observation finds belongs to the recording it was started on.
    if (observing_) log.warning("observation of '" + observing_->what() + "' cancelled");
    observing_.reset();  // cancels and waits
}

void Document::applyObservation(pipeline::DemonstrationObservation outcome) {
    observed_ = std::move(outcome);
    resetGrasp(true);
    const perception::Observation& o = observed_->observation;
    if (o.status != perception::ObservationStatus::Ok) {
        log.warning(o.message);
        return;
    }
    log.info("observed '" + recording_name_ + "': reference frame " + std::to_string(o.reference_frame) +
             ", approach ends at frame " + std::to_string(o.approach_end_frame) + ", " +
             std::to_string(o.contact_count) + " contact candidates");
    for (const pipeline::ObservationNote& note : observed_->notes) {
        if (note.kind == pipeline::ObservationNote::Kind::Warning) log.warning(note.text);
        else log.info(note.text);
    }
}

void Document::addRoiToDatabase(const std::string& label) {
    const pipeline::PreGraspRecognition* recognised = recognition();
    if (!database_ || !recognised) return;
    const std::string& group = observed_->observation.approach_group;
    db::NewSample sample;
    sample.label = label;
    sample.group = group.empty() ? handpose::ApproachGroup::None : handpose::parseApproachGroup(group);
    sample.source = db::SampleSource::fromRecording(recording_->path().string(), recognised->frame, recognised->roi);
    sample.binary = recognised->binary;
    const auto ids = database_->addSamples({sample}, db::defaultFeatureSets());
    ++database_revision_;
    log.info("added the ROI of frame " + std::to_string(recognised->frame) + " as sample " + std::to_string(ids.front()) +
             " with label " + label);
}

}  // namespace grasp::studio
