#include "app/document.h"

#include <algorithm>

#include "core/assets.h"

#include "core/errors.h"
#include "synth/demonstration.h"

namespace fs = std::filesystem;

namespace grasp::studio {

Document::Document() = default;
Document::~Document() = default;  // the sessions' tasks cancel and wait in their destructors

void Document::openProject(const fs::path& dir) {
    project::Project p = project::Project::load(dir);
    log.info("opened project '" + p.name + "' (" + std::to_string(p.recordings.size()) + " recordings)");
    project_ = std::move(p);
    observation.drop();
    observation.clear();
    observation.setWorkArea(project_->work_area);
    grasp.reset(false);
    capture.forget();
    playback.close();
    updateDispatchDir();
    if (fs::exists(project_->database)) {
        try {
            database.open(project_->database);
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
    const rgbd::RecordingReader check(path);  // a folder that is no recording leaves the open one as it is
    observation.drop();
    observation.clear();
    grasp.reset(false);
    playback.open(path, name);
    updateDispatchDir();
    frameCamera();
}

void Document::updateDispatchDir() {
    const std::string name = playback.recordingName().empty() ? "plan" : playback.recordingName();
    // Without a project: beside where the studio was started.
    grasp.setDefaultDispatchDir(project_ ? project_->dir / "dispatch" / name : fs::path("dispatch") / name);
}

void Document::startObservation(int reference_frame, int approach_end) {
    observation.start(playback, database, reference_frame, approach_end);
}

void Document::observeRecording(int reference_frame, int approach_end) {
    startObservation(reference_frame, approach_end);
    waitForTasks();
}

void Document::pollTasks() {
    if (observation.poll()) grasp.reset(true);  // the grasp was made on the last observation
    if (const auto recorded = capture.takeFinished()) {
        const std::string name = recorded->recording.filename().string();
        // Another project may have been opened while it recorded: it stays where it was written.
        if (project_ && recorded->recording.parent_path() == project_->dir / "recordings") {
            project_->addRecording(name, "recordings/" + name, nullptr);
            openRecording(name);
        } else {
            log.info(recorded->recording.string() + " is not in the open project; open it from there");
        }
    }
    if (const auto calibrated = capture.takeCalibration()) {
        // Its recording.json has the new X_WC: the open recording is read again to use it.
        if (playback.recording() && fs::equivalent(playback.recording()->path(), calibrated->recording)) {
            const std::string name = playback.recordingName();
            openRecording(project_ && project_->find(name) ? name : calibrated->recording.string());
        }
    }
    grasp.pollDispatch();
    grasp.pollSweep();
    database.pollEvaluation();
}

void Document::waitForTasks() {
    capture.wait();
    capture.waitForCalibration();
    observation.wait();
    grasp.waitForDispatch();
    grasp.waitForSweep();
    database.waitForEvaluation();
    pollTasks();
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

namespace {

// A recording's name becomes its folder under recordings/: one plain name.
void requirePlainName(const std::string& name) {
    if (name.empty() || name == "." || name == ".." || name.find_first_of("/\\") != std::string::npos)
        throw InputError("a new recording's name '" + name + "' must be a plain name, without '/', '\\' or '..'");
}

}  // namespace

std::string Document::freeRecordingName(const std::string& name) const {
    requirePlainName(name);
    std::string free_name = name;
    for (int n = 2; project_->find(free_name) || fs::exists(project_->dir / "recordings" / free_name); ++n)
        free_name = name + "_" + std::to_string(n);
    return free_name;
}

void Document::startRecording(const std::string& source, const std::string& name, int max_frames) {
    if (!project_) throw InputError("open a project first: a recording is made into it");
    capture.start(source, project_->dir / "recordings" / freeRecordingName(name), max_frames, false);
}

void Document::startCalibration(const std::string& board) {
    if (!playback.recording()) throw InputError("open a recording first: its camera is calibrated");
    capture.startCalibration(playback.recording()->path(), findBoard(board));
}

void Document::jumpToMark(const std::string& mark) {
    const perception::Observation* o = observation.observation();
    const std::optional<int> to = markFrame(o, mark, playback.frameIndex());
    if (!to)
        throw InputError(stageMarks(o).empty() ? "no stage marks: observe the recording first"
                         : mark == "next" || mark == "previous"
                             ? "no " + mark + " mark from frame " + std::to_string(playback.frameIndex())
                             : "no " + mark + " mark in this observation");
    playback.goToFrame(*to);
}

fs::path Document::findBoard(const std::string& board) const {
    const fs::path given(board);
    if (board.empty()) throw InputError("name a board file (grasp-studio-board), e.g. boards/hiro_table.json");
    if (given.is_absolute()) return given;
    for (const auto& part : given)
        if (part == "..")
            throw InputError("board file '" + board + "': give it inside the project or assets/, without '..'");
    std::vector<fs::path> tried;
    if (project_) tried.push_back(project_->dir / given);
    tried.push_back(assetsDir("") / given);
    for (const fs::path& p : tried)
        if (fs::is_regular_file(p)) return p;
    std::string where;
    for (const fs::path& p : tried) where += (where.empty() ? "" : " nor ") + p.string();
    throw InputError("board file '" + board + "' is neither " + where);
}

void Document::startImport(const std::string& path, const std::string& name) {
    if (!project_) throw InputError("open a project first: a recording is imported into it");
    capture.start(path, project_->dir / "recordings" / freeRecordingName(name), -1, true);
}

void Document::startGeneration(const std::string& name, const nlohmann::json& generator) {
    if (!project_) throw InputError("open a project first: demonstrations are generated into it");
    if (generation_) throw InputError("a demonstration is being generated already");
    const std::string free_name = freeRecordingName(name);
    const synth::DemoOptions options = synth::demoOptionsFromJson(generator, (project_->dir / "project.json").string(),
                                                                  "generator");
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
