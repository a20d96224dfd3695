#include "pipeline/teach.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/errors.h"
#include "core/json_fields.h"
#include "db/database.h"
#include "dispatch/sim.h"
#include "grasp/grasp_types.h"
#include "perception/observer.h"
#include "pipeline/hand_model_approach.h"
#include "pipeline/plan_in_scene.h"
#include "pipeline/recognise_pre_grasp.h"
#include "rgbd/recording.h"
#include "robot/gripper.h"

namespace fs = std::filesystem;

namespace grasp::pipeline {
namespace {

double seconds(std::chrono::steady_clock::time_point since) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

/// Draws W geometry over a recording's colour image.
class Overlay {
public:
    Overlay(const rgbd::RecordingInfo& info, cv::Mat image) : info_(info), image_(std::move(image)) {}
    bool pixel(const Eigen::Vector3d& p_W, cv::Point& px) const {
        const Eigen::Vector3d p_C = info_.X_WC.inverse() * p_W;
        if (p_C.z() <= 0.05) return false;
        const Eigen::Vector2d uv = info_.intrinsics.project(p_C);
        px = cv::Point(static_cast<int>(std::lround(uv.x())), static_cast<int>(std::lround(uv.y())));
        return true;
    }
    void line(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const cv::Scalar& bgr, int width = 2) {
        cv::Point pa, pb;
        if (pixel(a, pa) && pixel(b, pb)) cv::line(image_, pa, pb, bgr, width, cv::LINE_AA);
    }
    void dot(const Eigen::Vector3d& p, const cv::Scalar& bgr, int radius = 3, const std::string& label = "") {
        cv::Point px;
        if (!pixel(p, px)) return;
        cv::circle(image_, px, radius, bgr, cv::FILLED, cv::LINE_AA);
        if (!label.empty()) cv::putText(image_, label, px + cv::Point(5, -5), cv::FONT_HERSHEY_SIMPLEX, 0.45, bgr, 1, cv::LINE_AA);
    }
    void box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const cv::Scalar& bgr) {
        for (int i = 0; i < 8; ++i)
            for (int axis = 0; axis < 3; ++axis) {
                if (i & (1 << axis)) continue;
                const int j = i | (1 << axis);
                auto corner = [&](int k) {
                    return Eigen::Vector3d(k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(), k & 4 ? hi.z() : lo.z());
                };
                line(corner(i), corner(j), bgr, 1);
            }
    }
    void triad(const Eigen::Isometry3d& X, double len = 0.04) {
        line(X.translation(), X * Eigen::Vector3d(len, 0, 0), {0, 0, 255});
        line(X.translation(), X * Eigen::Vector3d(0, len, 0), {0, 200, 0});
        line(X.translation(), X * Eigen::Vector3d(0, 0, len), {255, 80, 0});
    }
    /// The gripper at X_WL (wrist link) opened to `width`: fingers as pivot -> knuckle -> tip.
    void gripper(const Eigen::Isometry3d& X_WL, double width, const cv::Scalar& bgr) {
        for (const robot::FingerSegments& f : robot::fingerSegmentsL(width, 0.0)) {
            line(X_WL.translation(), X_WL * f.pivot, bgr);
            line(X_WL * f.pivot, X_WL * f.knuckle, bgr);
            line(X_WL * f.knuckle, X_WL * f.tip, bgr, 3);
        }
    }
    void text(const std::string& s, int row) {
        cv::putText(image_, s, {8, 20 + 18 * row}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0}, 3, cv::LINE_AA);
        cv::putText(image_, s, {8, 20 + 18 * row}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {255, 255, 255}, 1, cv::LINE_AA);
    }
    void save(const fs::path& path) const {
        if (!cv::imwrite(path.string(), image_)) throw InputError(path.string() + ": cannot write the picture");
    }

private:
    rgbd::RecordingInfo info_;
    cv::Mat image_;
};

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

std::string fixed(double v, const char* f) {
    if (!std::isfinite(v)) return "-";
    char buf[64];
    std::snprintf(buf, sizeof buf, f, v);
    return buf;
}

struct Demo {
    const project::RecordingEntry* entry;
    perception::Observation observation;
};

}  // namespace

int TeachReport::succeeded() const {
    int n = 0;
    for (const TeachCase& c : cases) n += c.stopped_at.empty() && c.sim_ok;
    return n;
}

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
    const robot::HiroModel model = robot::HiroModel::load();
    fs::create_directories(out_dir);

    perception::ObserveOptions observe;
    observe.scene.work_area = project.work_area;
    const int total = static_cast<int>(project.recordings.size());
    int done = 0;

    // Observe everything first: recordings with no hand are scenes to reproduce grasps in. The
    // recordings are independent, so they are observed on all cores; the results are taken in the
    // project's order.
    struct Observed {
        std::optional<perception::Observation> observation;
        std::optional<SceneObservation> scene;  // a recording with no hand
        std::string error;
    };
    std::vector<Observed> observed(project.recordings.size());
    {
        std::atomic<size_t> next{0};
        std::mutex progress_mutex;
        auto work = [&]() {
            for (size_t i = next++; i < observed.size(); i = next++) {
                const project::RecordingEntry& e = project.recordings[i];
                if (progress) {
                    const std::lock_guard<std::mutex> lock(progress_mutex);
                    progress(done++, total, "observing " + e.name);
                }
                try {
                    perception::Observation o = perception::observeRecording(e.path, observe);
                    if (o.status == perception::ObservationStatus::NoHandSeen) observed[i].scene = observeScene(e.path, o);
                    else observed[i].observation = std::move(o);
                } catch (const InputError& err) {
                    observed[i].error = err.what();
                }
            }
        };
        const unsigned workers = std::clamp(std::thread::hardware_concurrency(), 1u, 8u);
        std::vector<std::thread> pool;
        for (unsigned k = 1; k < workers; ++k) pool.emplace_back(work);
        work();
        for (auto& t : pool) t.join();
    }
    std::vector<Demo> demos;
    std::map<std::string, SceneObservation> scenes;  // object -> its first scene
    std::vector<TeachCase> failed_observations;
    for (size_t i = 0; i < observed.size(); ++i) {
        const project::RecordingEntry& e = project.recordings[i];
        Observed& r = observed[i];
        TeachCase c;
        c.demonstration = e.name;
        if (r.scene) {
            report.scenes.push_back(e.name);
            if (r.scene->object && !scenes.count(r.scene->object->object)) scenes.emplace(r.scene->object->object, std::move(*r.scene));
        } else if (!r.error.empty() || r.observation->status != perception::ObservationStatus::Ok) {
            c.stopped_at = "observe", c.reason = r.error.empty() ? r.observation->message : r.error;
            failed_observations.push_back(c);
        } else {
            demos.push_back({&e, std::move(*r.observation)});
        }
    }

    RecognitionOptions recognition;
    if (options.method == "paper") recognition.recogniser = handpose::RecogniserOptions::paper();
    // One recogniser for all demonstrations: the database does not change while teaching.
    std::optional<handpose::Recogniser> recogniser;
    if (!demos.empty()) recogniser.emplace(recognition.recogniser, database.examples(recognition.recogniser.features));
    for (Demo& d : demos) {
        const auto tc = std::chrono::steady_clock::now();
        TeachCase c;
        c.demonstration = d.entry->name;
        const fs::path dir = out_dir / c.demonstration;
        fs::create_directories(dir);
        // A case that stops earlier than in a previous run into the same folder must not leave that
        // run's later stages beside its own: they would say it was planned and held.
        for (const char* stale : {"observation.json", "grasp.json", "plan.json", "sim.json", "observe.png", "map.png", "plan.png"})
            fs::remove(dir / stale);
        const Truth truth = readTruth(d.entry->path);
        c.human_type_truth = truth.human_type;
        c.approach_end_truth = truth.approach_end_frame;
        auto stop = [&](const std::string& stage, const std::string& why) {
            c.stopped_at = stage, c.reason = why;
            c.seconds = seconds(tc);
            report.cases.push_back(c);
        };

        // Observe (done above), recognise, the recognised type's hand model where the camera cannot
        // see the hand's nearest part, the object's pose.
        const auto rec = recognisePreGrasp(d.entry->path, d.observation, *recogniser, recognition);
        HandModelApproachOptions hand_model_options;
        hand_model_options.observe = observe;
        const auto hand_model =
            rec ? refineApproachEndByHandModel(d.entry->path, d.observation, rec->human_type, hand_model_options) : std::nullopt;
        c.approach_end_frame = d.observation.approach_end_frame;
        if (!d.observation.near_range_warning.empty()) c.notes.push_back(d.observation.near_range_warning);
        if (hand_model && !hand_model->depth_frames.empty()) c.notes.push_back(nearRangeDepthNote(*hand_model));
        nlohmann::json obs = perception::observationToJson(d.observation);
        std::string why;
        const auto pose = objectPoseOfDemonstration(d.entry->path, d.observation, &why);
        addObjectPoseToJson(pose, obs);
        if (pose) c.object = pose->object;
        if (rec) addRecognitionToJson(*rec, obs);
        if (hand_model) obs["hand_model"] = handModelApproachToJson(*hand_model);
        writeJsonFileAtomic(dir / "observation.json", obs);
        c.files["observation"] = c.demonstration + "/observation.json";

        const rgbd::RecordingReader reader(d.entry->path);
        const int shown = std::clamp(d.observation.approach_end_frame, 0, reader.frameCount() - 1);
        const cv::Mat shown_color = reader.readFrame(shown).color;
        {
            Overlay img(reader.info(), shown_color.clone());
            for (size_t i = 1; i < d.observation.track.size(); ++i) {
                const auto &a = d.observation.track[i - 1], &b = d.observation.track[i];
                img.line(a.centroid_W, b.centroid_W,
                         b.frame <= d.observation.approach_end_frame ? cv::Scalar(0, 200, 255) : cv::Scalar(255, 0, 255));
            }
            if (d.observation.contact_count > 0)
                img.box(d.observation.contact_min_W, d.observation.contact_max_W, {0, 255, 0});
            img.text(c.demonstration + ": observe, frame " + std::to_string(shown) + " (approach end)", 0);
            img.text("track: approach (orange), final grasp (magenta); contact candidates (green)", 1);
            if (rec) img.text("recognised type " + rec->label + " -> robot type " + std::to_string(rec->robot_type), 2);
            img.save(dir / "observe.png");
            c.images["observe"] = c.demonstration + "/observe.png";
        }
        if (!rec) {
            stop("recognise", "no pre-grasp type: too little skin in the ROI or no example of group " +
                                  d.observation.approach_group + " in the database");
            continue;
        }
        c.human_type = rec->human_type;
        c.robot_type = rec->robot_type;

        // Map.
        const grasping::MappingInput in = grasping::mappingInputFromObservation(obs, (dir / "observation.json").string());
        grasping::MappingOptions mapping;
        mapping.mode = options.mode;
        const grasping::MappingResult mapped = grasping::mapGrasp(in, mapping);
        if (!mapped.grasp) {
            stop("map", mapped.reason);
            continue;
        }
        writeJsonFileAtomic(dir / "grasp.json", grasping::graspToJson(*mapped.grasp));
        c.files["grasp"] = c.demonstration + "/grasp.json";
        {
            const grasping::GraspMapping& g = *mapped.grasp;
            Overlay img(reader.info(), shown_color.clone());
            img.line(g.line.point_W - 0.15 * g.line.direction_W, g.line.point_W + 0.15 * g.line.direction_W, {255, 255, 0});
            img.box(in.candidates_W.min, in.candidates_W.max, {0, 255, 0});
            img.triad(g.X_WA);
            img.triad(g.X_WT);
            img.gripper(g.X_WT * robot::X_LGForWidth(g.width_m).inverse(), g.width_m, {255, 255, 255});
            img.dot(g.c1_W, {0, 0, 255}, 4, "C1");
            img.dot(g.c2_W, {255, 0, 0}, 4, "C2");
            img.text(c.demonstration + ": map (" + grasping::modeName(g.mode) + "), robot type " +
                         std::to_string(g.robot_type) + ", W = " + fixed(1000.0 * g.width_m, "%.1f") + " mm",
                     0);
            img.text("approach line (cyan), approach and target frames, gripper at the target", 1);
            img.save(dir / "map.png");
            c.images["map"] = c.demonstration + "/map.png";
        }

        // The scene to reproduce in: another recording of the same object, else this one.
        const SceneObservation* scene = nullptr;
        if (auto it = scenes.find(c.object); it != scenes.end()) scene = &it->second;
        c.scene = scene ? fs::path(scene->recording).filename().string() : c.demonstration;
        std::optional<robot::GraspGoal> goal = goalInScene(*mapped.grasp, scene, &why);
        if (!goal) {
            stop("scene", why);
            continue;
        }
        if (truth.human_type > 0) {
            Eigen::Isometry3d carry = Eigen::Isometry3d::Identity();
            if (scene) {
                const Truth scene_truth = readTruth(scene->recording);
                if (scene_truth.present) carry = scene_truth.X_WO * truth.X_WO.inverse();
            }
            const Eigen::Vector3d dir_true = carry.linear() * truth.direction_W;
            c.direction_error_deg =
                std::acos(std::clamp(goal->X_WT.linear().col(0).dot(dir_true), -1.0, 1.0)) * 180.0 / M_PI;
            c.target_error_m = (goal->X_WT.translation() - carry * truth.target_W).norm();
            c.width_error_m = std::abs(goal->width_m - truth.width_m);
        }

        // Plan and simulate.
        const robot::PlanResult planned = robot::planGrasp(model, *goal);
        if (!planned.plan) {
            stop("plan", planned.reason);
            continue;
        }
        const robot::Plan& plan = *planned.plan;
        nlohmann::json plan_doc = robot::planToJson(plan);
        if (scene) plan_doc["scene"] = sceneToJson(*scene);
        writeJsonFileAtomic(dir / "plan.json", plan_doc);
        c.files["plan"] = c.demonstration + "/plan.json";
        c.arm = robot::armName(plan.arm);
        c.plan_duration_s = plan.duration_s();
        c.tilt_deg = plan.tilt_deg;
        c.plan_safe = plan.safe();
        c.notes.insert(c.notes.end(), plan.notes.begin(), plan.notes.end());
        dispatch::SimResult sim;
        if (plan.safe()) {
            sim = dispatch::simulatePlan(model, plan);
            writeJsonFileAtomic(dir / "sim.json", dispatch::simResultToJson(sim));
            c.files["sim"] = c.demonstration + "/sim.json";
            c.sim_ok = sim.ok;
            c.sim_summary = sim.summary;
        }
        {
            const rgbd::RecordingReader scene_reader(scene ? fs::path(scene->recording) : d.entry->path);
            const int frame = scene ? scene->reference_frame : d.observation.reference_frame;
            Overlay img(scene_reader.info(), scene_reader.readFrame(frame).color.clone());
            // The gripper's path and the arm at the grasp.
            for (int i = 1; i <= 60; ++i) {
                const double ta = plan.duration_s() * (i - 1) / 60.0, tb = plan.duration_s() * i / 60.0;
                const Eigen::Isometry3d Xa = model.forward(plan.arm, robot::jointsAt(plan, ta)) * robot::X_LG();
                const Eigen::Isometry3d Xb = model.forward(plan.arm, robot::jointsAt(plan, tb)) * robot::X_LG();
                img.line(Xa.translation(), Xb.translation(), {0, 200, 255}, 1);
            }
            const auto close = std::find_if(plan.waypoints.begin(), plan.waypoints.end(),
                                            [](const robot::Waypoint& w) { return w.name == "close"; });
            const auto links = model.linkPoses(plan.arm, close->q);
            for (int k = 1; k < 6; ++k) img.line(links[k - 1].translation(), links[k].translation(), {200, 200, 200}, 4);
            img.gripper(links[5], plan.close_width_m, {255, 255, 255});
            img.triad(plan.goal.X_WT);
            img.dot(plan.goal.c1_W, {0, 0, 255}, 4, "C1");
            img.dot(plan.goal.c2_W, {255, 0, 0}, 4, "C2");
            img.text(c.demonstration + " in " + c.scene + ": " + c.arm + " arm, " + fixed(plan.duration_s(), "%.1f") +
                         " s, " + (plan.safe() ? "checks pass" : "REFUSED: " + plan.refusal()),
                     0);
            img.text(plan.safe() ? (sim.ok ? "sim: " + sim.summary : "sim FAILED: " + sim.summary) : "", 1);
            img.save(dir / "plan.png");
            c.images["plan"] = c.demonstration + "/plan.png";
        }
        if (!plan.safe()) {
            stop("plan", "unsafe: " + plan.refusal());
            continue;
        }
        if (!sim.ok) {
            stop("sim", sim.summary);
            continue;
        }
        c.seconds = seconds(tc);
        report.cases.push_back(c);
        if (progress) progress(done, total, c.demonstration + " taught");
    }
    for (TeachCase& c : failed_observations) report.cases.push_back(c);
    report.seconds = seconds(t0);
    return report;
}

nlohmann::json teachReportToJson(const TeachReport& report) {
    auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
    nlohmann::json cases = nlohmann::json::array();
    for (const TeachCase& c : report.cases)
        cases.push_back({{"demonstration", c.demonstration},
                         {"scene", c.scene},
                         {"object", c.object},
                         {"stopped_at", c.stopped_at.empty() ? nlohmann::json() : nlohmann::json(c.stopped_at)},
                         {"reason", c.reason},
                         {"approach_end_frame", c.approach_end_frame},
                         {"approach_end_truth", c.approach_end_truth},
                         {"human_type", c.human_type},
                         {"human_type_truth", c.human_type_truth},
                         {"robot_type", c.robot_type},
                         {"direction_error_deg", num(c.direction_error_deg)},
                         {"target_error_m", num(c.target_error_m)},
                         {"width_error_m", num(c.width_error_m)},
                         {"arm", c.arm},
                         {"plan_duration_s", num(c.plan_duration_s)},
                         {"tilt_deg", c.tilt_deg},
                         {"plan_safe", c.plan_safe},
                         {"sim_ok", c.sim_ok},
                         {"sim_summary", c.sim_summary},
                         {"notes", c.notes},
                         {"images", c.images},
                         {"files", c.files},
                         {"seconds", c.seconds}});
    return {{"format", "grasp-studio-teach-report"}, {"version", 1},         {"project", report.project},
            {"seconds", report.seconds},             {"scenes", report.scenes}, {"succeeded", report.succeeded()},
            {"cases", cases}};
}

void writeTeachReport(const TeachReport& report, const fs::path& out_dir) {
    writeJsonFileAtomic(out_dir / "report.json", teachReportToJson(report));
    auto esc = [](const std::string& s) {
        std::string o;
        for (char ch : s) o += ch == '<' ? "&lt;" : ch == '>' ? "&gt;" : ch == '&' ? "&amp;" : std::string(1, ch);
        return o;
    };
    std::ostringstream h;
    h << "<!doctype html><html><head><meta charset=\"utf-8\"><title>Grasp Studio: teach " << esc(report.project)
      << "</title><style>body{font-family:sans-serif;margin:1.5em}table{border-collapse:collapse}"
         "td,th{border:1px solid #bbb;padding:3px 6px;font-size:13px}th{background:#eee}.ok{background:#d8f5d0}"
         ".bad{background:#f8d4d0}img{width:320px;margin:2px}</style></head><body>\n";
    h << "<h1>Teach: " << esc(report.project) << "</h1>\n<p>" << report.succeeded() << " of " << report.cases.size()
      << " demonstrations taught and held in simulation, in " << fixed(report.seconds, "%.1f") << " s. Scenes: ";
    for (const auto& s : report.scenes) h << esc(s) << " ";
    h << "</p>\n<table><tr><th>demonstration</th><th>scene</th><th>approach end (truth)</th><th>type (truth)</th>"
         "<th>robot type</th><th>direction error</th><th>target error</th><th>width error</th><th>arm</th>"
         "<th>plan</th><th>result</th></tr>\n";
    for (const TeachCase& c : report.cases) {
        const bool ok = c.stopped_at.empty() && c.sim_ok;
        h << "<tr class=\"" << (ok ? "ok" : "bad") << "\"><td>" << esc(c.demonstration) << "</td><td>" << esc(c.scene)
          << "</td><td>" << c.approach_end_frame << " (" << c.approach_end_truth << ")</td><td>" << c.human_type << " ("
          << c.human_type_truth << ")</td><td>" << c.robot_type << "</td><td>" << fixed(c.direction_error_deg, "%.1f&deg;")
          << "</td><td>" << fixed(1000.0 * c.target_error_m, "%.1f mm") << "</td><td>"
          << fixed(1000.0 * c.width_error_m, "%.1f mm") << "</td><td>" << esc(c.arm) << "</td><td>"
          << fixed(c.plan_duration_s, "%.1f s") << (c.tilt_deg != 0.0 ? fixed(c.tilt_deg, ", tilt %.0f&deg;") : "")
          << "</td><td>" << (ok ? "held: " + esc(c.sim_summary) : esc(c.stopped_at) + ": " + esc(c.reason)) << "</td></tr>\n";
    }
    h << "</table>\n";
    for (const TeachCase& c : report.cases) {
        h << "<h3>" << esc(c.demonstration) << "</h3>";
        for (const char* stage : {"observe", "map", "plan"})
            if (auto it = c.images.find(stage); it != c.images.end())
                h << "<a href=\"" << it->second << "\"><img src=\"" << it->second << "\" alt=\"" << stage << "\"></a>";
        for (const auto& n : c.notes) h << "<br><small>note: " << esc(n) << "</small>";
        h << "\n";
    }
    h << "</body></html>\n";
    const fs::path file = out_dir / "report.html", tmp = out_dir / ".report.html.tmp";
    {
        std::ofstream f(tmp);
        f << h.str();
        if (!f) throw InputError(tmp.string() + ": cannot write the report");
    }
    fs::rename(tmp, file);
}

}  // namespace grasp::pipeline
