// Where on the table HIRO can reproduce a taught grasp (issue 28, item 5): the grasp carried to the
// object at every pose of a grid over the table (positions, and turns about the vertical from how it
// was demonstrated), planned, and each safe plan run in the kinematic sim. What the operator should
// know before demonstrating: where the robot will take the object from, and where not, and why.
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "grasp/mapping.h"
#include "robot/hiro_model.h"
#include "robot/plan.h"

namespace grasp::pipeline {

struct ReachabilityOptions {
    /// The table area swept (the object's origin in W, metres): in front of HIRO, within both arms'
    /// reach. The documented execution area is this grid (docs/robot.md).
    double x_min_m = 0.25, x_max_m = 0.55;
    double y_min_m = -0.30, y_max_m = 0.30;
    double step_m = 0.05;
    /// The object turned about the vertical by these angles from its demonstrated yaw, at each position.
    std::vector<double> yaw_offsets_deg = {-20.0, 0.0, 20.0};
    robot::PlanOptions plan;
    bool simulate = true;  ///< run each safe plan in the kinematic sim (false: a safe plan counts)
};

/// One pose of the grid and what became of the grasp there.
struct ReachabilityPose {
    double x_m = 0.0, y_m = 0.0, yaw_offset_deg = 0.0;
    bool held = false;
    /// "held", or the first thing that stopped it: "out of reach", a failed plan check's name
    /// ("link_table_clearance", ...), or "sim: " and the sim's first failure.
    std::string outcome;
    std::string detail;  ///< the planner's or the sim's sentence
    std::string arm;     ///< the arm that was planned ("" when none reaches)
};

struct ReachabilityMap {
    std::string object;
    int human_type = 0, robot_type = 0;
    Eigen::Isometry3d X_WO_demonstrated = Eigen::Isometry3d::Identity();
    ReachabilityOptions options;
    int columns = 0, rows = 0;            ///< grid positions along x and along y
    std::vector<ReachabilityPose> poses;  ///< row-major over (y, x), the yaw offsets innermost
    bool complete = true;                 ///< false: stopped by its progress callback before the end

    /// One grid position: where it is and how many of its turns held.
    struct Cell {
        double x_m = 0.0, y_m = 0.0;
        int held = 0, turns = 0;
    };
    /// The positions swept so far, in the poses' order (what the pictures colour).
    std::vector<Cell> cells() const;

    int held() const;
    /// Outcome -> count, over all poses.
    std::map<std::string, int> outcomes() const;
};

/// (done, total): progress over the grid's poses; returning false stops the sweep there.
using ReachabilityProgress = std::function<bool(int, int)>;

/// Sweeps the grid. The grasp needs its object pose (X_WO: the demonstration's marker); the table
/// is the grasp's own (its table_plane_W) or the demo table. Throws InputError for a grasp with no
/// object pose or an empty grid.
ReachabilityMap reachabilityMap(const robot::HiroModel& model, const grasping::GraspMapping& grasp,
                                const ReachabilityOptions& options = {}, const ReachabilityProgress& progress = {});

/// reach.json: the grid, each pose's outcome, the counts.
nlohmann::json reachabilityToJson(const ReachabilityMap& map);

/// A top view of the table in W (x up the picture, y to the left, HIRO's waist at the bottom): one
/// cell per grid position coloured by the share of its yaws held (green all, amber some, red none),
/// the demonstrated pose marked, and a legend of the outcomes. Throws InputError when the PNG
/// cannot be written.
void drawReachabilityMap(const ReachabilityMap& map, const std::filesystem::path& png);

}  // namespace grasp::pipeline
