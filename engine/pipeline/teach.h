// `grasp-studio teach PROJECT`: every demonstration of a project through observe -> recognise ->
// map -> plan (carried to a scene of the same object at another pose, where the project has one)
// -> dispatch sim, with the figures against the synthetic truth where there is one, pictures of
// each stage, and an HTML report.
#pragma once

#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "grasp/mapping.h"
#include "pipeline/reachability.h"
#include "project/project.h"

namespace grasp::pipeline {

struct TeachOptions {
    grasping::MappingMode mode = grasping::MappingMode::Paper;
    std::string method = "best";     ///< the recogniser: paper or best
    std::filesystem::path database;  ///< {} = the project's
    /// Also sweep each taught grasp over the table (reach.json, reach.png per case): where HIRO can
    /// reproduce it. Off by default: a sweep is a few hundred plans per case.
    bool reachability = false;
    ReachabilityOptions reach = teachReachabilityOptions();

    /// The sweep teach makes: the default area on a 10 cm grid, the object as demonstrated, not
    /// turned (28 poses a case; `grasp-studio reach` draws the finer map of one grasp).
    static ReachabilityOptions teachReachabilityOptions() {
        ReachabilityOptions o;
        o.step_m = 0.10;
        o.yaw_offsets_deg = {0.0};
        return o;
    }
};

/// One demonstration through the pipeline. NaN figures were not measured (no truth, or a stage stopped).
struct TeachCase {
    std::string demonstration;  ///< recording name
    std::string scene;          ///< the recording it was planned in (itself when the project has no other)
    std::string object;
    std::string stopped_at;  ///< "" when every stage ran, else observe, recognise, map, scene, plan or sim
    std::string reason;      ///< why it stopped
    int approach_end_frame = -1, approach_end_truth = -1;
    int human_type = 0, human_type_truth = 0, robot_type = 0;
    double direction_error_deg = std::numeric_limits<double>::quiet_NaN();  ///< at the scene, vs truth
    double target_error_m = std::numeric_limits<double>::quiet_NaN();
    double width_error_m = std::numeric_limits<double>::quiet_NaN();
    std::string arm;
    double plan_duration_s = std::numeric_limits<double>::quiet_NaN();
    double tilt_deg = 0.0;
    bool plan_safe = false, sim_ok = false;
    std::string sim_summary;
    int reach_held = -1, reach_poses = 0;  ///< the reachability sweep's held poses of all tried (-1: not swept)
    std::vector<std::string> notes;
    std::map<std::string, std::string> images;  ///< stage -> image file, relative to the report
    std::map<std::string, std::string> files;   ///< observation / grasp / plan / sim -> JSON file
    double seconds = 0.0;
};

struct TeachReport {
    std::string project;
    std::vector<TeachCase> cases;
    std::vector<std::string> scenes;  ///< recordings with no hand: places to reproduce grasps at
    double seconds = 0.0;
    int succeeded() const;
};

/// (done, total, what): progress per recording.
using TeachProgress = std::function<void(int, int, const std::string&)>;

/// Runs the project into `out_dir` (observation, grasp, plan, sim JSON and pictures per case).
/// Throws InputError when the project's database is missing or a recording is unreadable.
TeachReport teachProject(const project::Project& project, const std::filesystem::path& out_dir,
                         const TeachOptions& options = {}, const TeachProgress& progress = {});

/// report.html (a table of the figures and the pictures) and report.json beside it.
void writeTeachReport(const TeachReport& report, const std::filesystem::path& out_dir);

nlohmann::json teachReportToJson(const TeachReport& report);

}  // namespace grasp::pipeline
