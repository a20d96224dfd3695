#include "pipeline/teach.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>

#include "core/errors.h"
#include "core/json_fields.h"
#include "db/database.h"
#include "dispatch/sim.h"
#include "pipeline/observe_demonstration.h"
#include "pipeline/plan_in_scene.h"
#include "pipeline/teach_pictures.h"
#include "rgbd/recording.h"

namespace fs = std::filesystem;

namespace grasp::pipeline {
namespace {

double seconds(std::chrono::steady_clock::time_point since) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

struct Truth {
    bool present = false;
    int human_type = 0, approach_end_frame = -1;
    Eigen::Vector3d direction_W, target_W;
    double width_m = 0.0;
    Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
};

Truth readTruth(const fs::path& recording) {
    Truth t;
    const fs::path file = recording / "truth.json";
    if (!fs::exists(file)) return t;
    const nlohmann::json doc = readJsonFile(file);
    const JsonReader r(doc, file.string());
    t.present = true;
    t.X_WO = r.pose("X_WO");
    if (!r.has("human_type") || r.field("human_type").is_null()) return t;  // an object-only scene
    t.human_type = r.integer("human_type");
    t.approach_end_frame = r.integer("approach_end_frame");
    t.direction_W = r.vector3("approach_direction_W").normalized();
    t.target_W = r.vector3("target_position_W");
    t.width_m = r.number("grasp_width_m");
    return t;
}

/// One recording observed: a demonstration, or a scene (no hand) to reproduce grasps in, with the
/// colour images its pictures are drawn on, taken while its frames are decoded.
struct Observed {
    std::optional<DemonstrationObservation> demonstration;
    std::optional<SceneObservation> scene;
    std::string error;
    CameraImage approach_end_image;  ///< a demonstration's frame at its approach end
    CameraImage reference_image;     ///< its reference frame (for a scene, the frame it is planned in)
};

Observed observeOne(const project::RecordingEntry& entry, const DemonstrationOptions& options,
                    const handpose::Recogniser* recogniser) {
    Observed out;
    try {
        const rgbd::RecordingReader reader(entry.path, rgbd::FrameCaching::Keep);
        DemonstrationObservation d = observeDemonstration(reader, options, recogniser);
        const perception::Observation& o = d.observation;
        out.reference_image = {reader.info(), reader.readFrame(o.reference_frame).color};
        if (o.status == perception::ObservationStatus::NoHandSeen) {
            out.scene = observeScene(reader, o);
            return out;
        }
        const int shown = std::clamp(o.approach_end_frame, 0, reader.frameCount() - 1);
        out.approach_end_image = {reader.info(), reader.readFrame(shown).color};
        out.demonstration = std::move(d);
    } catch (const InputError& err) {
        out.error = err.what();
    }
    return out;
}

// Runs work(i) for every i < count on all cores (at most 8 threads); each thread sets up its own
// state once with `per_thread` (what must not be shared between threads, such as a HIRO model).
// What work(i) throws ends the run: the first error is rethrown here once every thread has stopped.
template <class PerThread, class Work>
void onAllCores(size_t count, const PerThread& per_thread, const Work& work) {
    std::atomic<size_t> next{0};
    std::mutex error_mutex;
    std::exception_ptr error;
    auto worker = [&]() {
        try {
            auto state = per_thread();
            for (size_t i = next++; i < count; i = next++) work(i, state);
        } catch (...) {
            const std::lock_guard<std::mutex> lock(error_mutex);
            if (!error) error = std::current_exception();
            next = count;  // the others stop after their current item
        }
    };
    const unsigned threads = std::clamp(std::thread::hardware_concurrency(), 1u, 8u);
    std::vector<std::thread> pool;
    for (unsigned k = 1; k < threads; ++k) pool.emplace_back(worker);
    worker();
    for (auto& t : pool) t.join();
    if (error) std::rethrow_exception(error);
}

// Every recording observed; they are independent, so on all cores, each thread with a recogniser of
// its own over the same examples. The results are in the project's order.
std::vector<Observed> observeAll(const project::Project& project, const DemonstrationOptions& options,
                                 const std::vector<handpose::Example>& examples, const TeachProgress& progress,
                                 int& done) {
    std::vector<Observed> observed(project.recordings.size());
    const int total = static_cast<int>(project.recordings.size());
    std::mutex progress_mutex;
    onAllCores(
        observed.size(),
        [&] { return std::make_unique<handpose::Recogniser>(options.recognition.recogniser, examples); },
        [&](size_t i, const std::unique_ptr<handpose::Recogniser>& recogniser) {
            const project::RecordingEntry& e = project.recordings[i];
            if (progress) {
                const std::lock_guard<std::mutex> lock(progress_mutex);
                progress(done++, total, "observing " + e.name);
            }
            observed[i] = observeOne(e, options, recogniser.get());
        });
    return observed;
}

/// What every case of a run shares.
struct TeachRun {
    const fs::path& out_dir;
    const TeachOptions& options;
    const std::map<std::string, SceneObservation>& scenes;   ///< object -> its first scene
    const std::map<std::string, CameraImage>& scene_images;  ///< scene recording -> its reference frame
};

/// One case on its way through the stages; each stage returns false where the case stops.
struct CaseRun {
    TeachCase c;
    fs::path dir;
    Truth truth;
    const Observed* observed = nullptr;
    std::optional<grasping::MappingInput> input;
    std::optional<grasping::GraspMapping> grasp;
    const SceneObservation* scene = nullptr;
    std::optional<robot::GraspGoal> goal;

    bool stop(const std::string& stage, const std::string& why) {
        c.stopped_at = stage, c.reason = why;
        return false;
    }
};

bool writeObservation(CaseRun& r) {
    const DemonstrationObservation& d = *r.observed->demonstration;
    r.c.approach_end_frame = d.observation.approach_end_frame;
    r.c.notes = d.notesOf({ObservationNote::Kind::Correction, ObservationNote::Kind::Warning});
    if (d.object_pose) r.c.object = d.object_pose->object;
    writeJsonFileAtomic(r.dir / "observation.json", observationFileJson(d));
    r.c.files["observation"] = r.c.demonstration + "/observation.json";
    const int shown = std::clamp(d.observation.approach_end_frame, 0, d.observation.frame_count - 1);
    drawObservationPicture(r.observed->approach_end_image, shown, r.c.demonstration, d, r.dir / "observe.png");
    r.c.images["observe"] = r.c.demonstration + "/observe.png";
    if (!d.recognition) return r.stop("recognise", "no pre-grasp type: " + d.recognition.reason());
    r.c.human_type = d.recognition->human_type;
    r.c.robot_type = d.recognition->robot_type;
    return true;
}

bool mapCase(CaseRun& r, const TeachRun& run) {
    try {
        r.input = mappingInputOf(*r.observed->demonstration, (r.dir / "observation.json").string());
    } catch (const InputError& e) {
        return r.stop("map", e.what());  // no candidates: this case has no grasp, the others still do
    }
    grasping::MappingOptions mapping;
    mapping.mode = run.options.mode;
    const grasping::MappingResult mapped = grasping::mapGrasp(*r.input, mapping);
    if (!mapped) return r.stop("map", mapped.reason());
    r.grasp = *mapped;
    writeJsonFileAtomic(r.dir / "grasp.json", grasping::graspToJson(*r.grasp));
    r.c.files["grasp"] = r.c.demonstration + "/grasp.json";
    drawMappingPicture(r.observed->approach_end_image, r.c.demonstration, *r.input, *r.grasp, r.dir / "map.png");
    r.c.images["map"] = r.c.demonstration + "/map.png";
    return true;
}

// The figures at the scene against the truth carried there (where both recordings have one).
void measureAgainstTruth(CaseRun& r) {
    if (r.truth.human_type <= 0) return;
    Eigen::Isometry3d carry = Eigen::Isometry3d::Identity();
    if (r.scene) {
        const Truth scene_truth = readTruth(r.scene->recording);
        if (scene_truth.present) carry = scene_truth.X_WO * r.truth.X_WO.inverse();
    }
    const Eigen::Vector3d dir_true = carry.linear() * r.truth.direction_W;
    r.c.direction_error_deg = std::acos(std::clamp(r.goal->X_WT.linear().col(0).dot(dir_true), -1.0, 1.0)) * 180.0 /
                              M_PI;
    r.c.target_error_m = (r.goal->X_WT.translation() - carry * r.truth.target_W).norm();
    r.c.width_error_m = std::abs(r.goal->width_m - r.truth.width_m);
}

// The scene to reproduce in: another recording of the same object, else the demonstration itself.
bool carryToScene(CaseRun& r, const TeachRun& run) {
    if (auto it = run.scenes.find(r.c.object); it != run.scenes.end()) r.scene = &it->second;
    r.c.scene = r.scene ? fs::path(r.scene->recording).filename().string() : r.c.demonstration;
    const Outcome<robot::GraspGoal> goal = goalInScene(*r.grasp, r.scene);
    if (!goal) return r.stop("scene", goal.reason());
    r.goal = *goal;
    measureAgainstTruth(r);
    return true;
}

bool planAndSimulate(CaseRun& r, const TeachRun& run, const robot::HiroModel& model) {
    const robot::PlanResult planned = robot::planGrasp(model, *r.goal);
    if (!planned.plan) return r.stop("plan", planned.plan.reason());
    const robot::Plan& plan = *planned.plan;
    nlohmann::json plan_doc = robot::planToJson(plan);
    if (r.scene) plan_doc["scene"] = sceneToJson(*r.scene);
    writeJsonFileAtomic(r.dir / "plan.json", plan_doc);
    r.c.files["plan"] = r.c.demonstration + "/plan.json";
    r.c.arm = robot::armName(plan.arm);
    r.c.plan_duration_s = plan.duration_s();
    r.c.tilt_deg = plan.tilt_deg;
    r.c.plan_safe = plan.safe();
    r.c.notes.insert(r.c.notes.end(), plan.notes.begin(), plan.notes.end());
    dispatch::SimResult sim;
    if (plan.safe()) {
        sim = dispatch::simulatePlan(model, plan);
        writeJsonFileAtomic(r.dir / "sim.json", dispatch::simResultToJson(sim));
        r.c.files["sim"] = r.c.demonstration + "/sim.json";
        r.c.sim_ok = sim.ok;
        r.c.sim_summary = sim.summary;
    }
    const CameraImage& scene_image = r.scene ? run.scene_images.at(r.scene->recording) : r.observed->reference_image;
    drawPlanPicture(scene_image, r.c.demonstration + " in " + r.c.scene, model, plan, sim, r.dir / "plan.png");
    r.c.images["plan"] = r.c.demonstration + "/plan.png";
    if (!plan.safe()) return r.stop("plan", "unsafe: " + plan.refusal());
    if (!sim.ok) return r.stop("sim", sim.summary);
    return true;
}

void sweepTable(CaseRun& r, const TeachRun& run, const robot::HiroModel& model) {
    ReachabilityMap map = reachabilityMap(model, *r.grasp, run.options.reach);
    if (map.object.empty()) map.object = r.c.object;
    writeJsonFileAtomic(r.dir / "reach.json", reachabilityToJson(map));
    drawReachabilityMap(map, r.dir / "reach.png");
    r.c.files["reach"] = r.c.demonstration + "/reach.json";
    r.c.images["reach"] = r.c.demonstration + "/reach.png";
    r.c.reach_held = map.held();
    r.c.reach_poses = static_cast<int>(map.poses.size());
}

TeachCase teachCase(const project::RecordingEntry& entry, const Observed& observed, const TeachRun& run,
                    const robot::HiroModel& model) {
    const auto started = std::chrono::steady_clock::now();
    CaseRun r;
    r.c.demonstration = entry.name;
    r.observed = &observed;
    r.dir = run.out_dir / r.c.demonstration;
    fs::create_directories(r.dir);
    // A case that stops earlier than in a previous run into the same folder must not leave that
    // run's later stages beside its own: they would say it was planned and held.
    for (const char* stale : {"observation.json", "grasp.json", "plan.json", "sim.json", "reach.json", "observe.png",
                              "map.png", "plan.png", "reach.png"})
        fs::remove(r.dir / stale);
    r.truth = readTruth(entry.path);
    r.c.human_type_truth = r.truth.human_type;
    r.c.approach_end_truth = r.truth.approach_end_frame;
    writeObservation(r) && mapCase(r, run) && carryToScene(r, run) && planAndSimulate(r, run, model);
    // Swept also where the case stopped at its scene: the map says whether that pose was the trouble.
    if (run.options.reachability && r.grasp && r.grasp->X_WO) sweepTable(r, run, model);
    r.c.seconds = seconds(started);
    return r.c;
}

}  // namespace

TeachReport teachProject(const project::Project& project, const fs::path& out_dir, const TeachOptions& options,
                         const TeachProgress& progress) {
    const auto t0 = std::chrono::steady_clock::now();
    TeachReport report;
    report.project = project.name;
    const fs::path db_path = options.database.empty() ? project.database : options.database;
    if (!fs::exists(db_path))
        throw InputError(db_path.string() + ": the project's hand-pose database is missing (grasp-studio prepare " +
                         project.dir.string() + " seeds it)");
    db::Database database = db::Database::open(db_path);
    robot::HiroModel::load();  // here, before any work, so that a broken URDF fails first
    fs::create_directories(out_dir);

    DemonstrationOptions observe;
    observe.observe.scene.work_area = project.work_area;
    if (options.method == "paper") observe.recognition.recogniser = handpose::RecogniserOptions::paper();
    // One set of examples for all demonstrations: the database does not change while teaching.
    const std::vector<handpose::Example> examples = database.examples(observe.recognition.recogniser.features);
    const int total = static_cast<int>(project.recordings.size());
    int done = 0;
    const std::vector<Observed> observed = observeAll(project, observe, examples, progress, done);

    std::map<std::string, SceneObservation> scenes;
    std::map<std::string, CameraImage> scene_images;
    std::vector<TeachCase> failed_observations;
    for (size_t i = 0; i < observed.size(); ++i) {
        const Observed& r = observed[i];
        if (r.scene) {
            report.scenes.push_back(project.recordings[i].name);
            if (r.scene->object && !scenes.count(r.scene->object->object)) {
                scenes.emplace(r.scene->object->object, *r.scene);
                scene_images.emplace(r.scene->recording, r.reference_image);
            }
        } else if (!r.error.empty() || !r.demonstration->ok()) {
            TeachCase c;
            c.demonstration = project.recordings[i].name;
            c.stopped_at = "observe", c.reason = r.error.empty() ? r.demonstration->observation.message : r.error;
            failed_observations.push_back(c);
        }
    }
    // The cases are independent too (each writes its own folder; the scenes are only read): on all
    // cores, reported in the project's order. Each thread has a HIRO model of its own: KDL's joints
    // keep their last pose in the chain, so one chain serves one thread.
    const TeachRun run{out_dir, options, scenes, scene_images};
    std::vector<std::optional<TeachCase>> taught(observed.size());
    std::mutex progress_mutex;
    onAllCores(
        observed.size(), [&] { return robot::HiroModel::load(); },
        [&](size_t i, const robot::HiroModel& own_model) {
            if (!observed[i].demonstration || !observed[i].demonstration->ok()) return;
            taught[i] = teachCase(project.recordings[i], observed[i], run, own_model);
            if (progress && taught[i]->stopped_at.empty()) {
                const std::lock_guard<std::mutex> lock(progress_mutex);
                progress(done, total, taught[i]->demonstration + " taught");
            }
        });
    for (auto& c : taught)
        if (c) report.cases.push_back(std::move(*c));
    for (TeachCase& c : failed_observations) report.cases.push_back(c);
    report.seconds = seconds(t0);
    return report;
}

}  // namespace grasp::pipeline
