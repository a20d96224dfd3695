#include "pipeline/reachability.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "core/errors.h"
#include "core/format.h"
#include "core/image_file.h"
#include "dispatch/sim.h"
#include "pipeline/plan_in_scene.h"

namespace grasp::pipeline {

int ReachabilityMap::held() const {
    return static_cast<int>(
        std::count_if(poses.begin(), poses.end(), [](const ReachabilityPose& p) { return p.held; }));
}

std::vector<ReachabilityMap::Cell> ReachabilityMap::cells() const {
    const size_t turns = options.yaw_offsets_deg.size();
    std::vector<Cell> out;
    for (size_t i = 0; turns > 0 && i + turns <= poses.size(); i += turns) {
        Cell c{poses[i].x_m, poses[i].y_m, 0, static_cast<int>(turns)};
        for (size_t k = 0; k < turns; ++k) c.held += poses[i + k].held;
        out.push_back(c);
    }
    return out;
}

std::map<std::string, int> ReachabilityMap::outcomes() const {
    std::map<std::string, int> counts;
    for (const ReachabilityPose& p : poses) ++counts[p.outcome];
    return counts;
}

namespace {

// The object's yaw about z_W: where its x axis points on the table.
double yawOf(const Eigen::Isometry3d& X_WO) { return std::atan2(X_WO.linear()(1, 0), X_WO.linear()(0, 0)); }

ReachabilityPose tryPose(const robot::HiroModel& model, const grasping::GraspMapping& grasp,
                         const SceneObservation& scene, double x, double y, double yaw_offset_deg,
                         const ReachabilityOptions& o) {
    ReachabilityPose pose{x, y, yaw_offset_deg, false, "", "", ""};
    const Outcome<robot::GraspGoal> goal = goalInScene(grasp, &scene);
    if (!goal) {
        pose.outcome = "no goal";
        pose.detail = goal.reason();
        return pose;
    }
    const robot::PlanResult planned = robot::planGrasp(model, *goal, o.plan);
    if (!planned.plan) {
        pose.outcome = "out of reach";
        pose.detail = planned.plan.reason();
        return pose;
    }
    const robot::Plan& plan = *planned.plan;
    pose.arm = robot::armName(plan.arm);
    if (!plan.safe()) {
        const auto failed = std::find_if(plan.checks.begin(), plan.checks.end(), [](const auto& c) { return !c.ok; });
        pose.outcome = failed->name;
        pose.detail = plan.refusal();
        return pose;
    }
    if (o.simulate) {
        const dispatch::SimResult sim = dispatch::simulatePlan(model, plan);
        if (!sim.ok) {
            pose.outcome = "sim";
            pose.detail = sim.summary;
            return pose;
        }
    }
    pose.held = true;
    pose.outcome = "held";
    return pose;
}

}  // namespace

ReachabilityMap reachabilityMap(const robot::HiroModel& model, const grasping::GraspMapping& grasp,
                                const ReachabilityOptions& o, const ReachabilityProgress& progress) {
    if (!grasp.X_WO)
        throw InputError(
            "the grasp has no object pose (no marker was seen in the demonstration): it cannot be "
            "carried over the table");
    if (!(o.step_m > 0.0) || !(o.x_max_m >= o.x_min_m) || !(o.y_max_m >= o.y_min_m) || o.yaw_offsets_deg.empty())
        throw InputError("the reachability grid is empty (step, x and y ranges, yaw offsets)");
    ReachabilityMap map;
    map.object = grasp.object;
    map.human_type = grasp.human_type;
    map.robot_type = grasp.robot_type;
    map.X_WO_demonstrated = *grasp.X_WO;
    map.options = o;
    map.columns = static_cast<int>(std::floor((o.x_max_m - o.x_min_m) / o.step_m + 1e-9)) + 1;
    map.rows = static_cast<int>(std::floor((o.y_max_m - o.y_min_m) / o.step_m + 1e-9)) + 1;

    // A scene of our own at each pose: the grasp's table, the object where the grid puts it.
    SceneObservation scene;
    scene.recording = "the reachability grid";
    if (grasp.table_plane_W) {
        scene.table.normal_W = grasp.table_plane_W->head<3>();
        scene.table.offset_m = grasp.table_plane_W->w();
    }
    perception::ObjectPose object;
    object.object = grasp.object;
    const double yaw0 = yawOf(*grasp.X_WO);
    const int total = map.columns * map.rows * static_cast<int>(o.yaw_offsets_deg.size());
    for (int row = 0; row < map.rows; ++row)
        for (int column = 0; column < map.columns; ++column)
            for (double offset_deg : o.yaw_offsets_deg) {
                const double x = o.x_min_m + column * o.step_m, y = o.y_min_m + row * o.step_m;
                // Turned about the vertical through its origin, then moved: the object stands on the
                // table as it did, at the same height.
                Eigen::Isometry3d X_WO = *grasp.X_WO;
                X_WO.linear() = Eigen::AngleAxisd(offset_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()) * X_WO.linear();
                X_WO.translation().head<2>() = Eigen::Vector2d(x, y);
                object.X_WO = X_WO;
                object.yaw_deg = (yaw0 * 180.0 / M_PI) + offset_deg;
                scene.object = object;
                map.poses.push_back(tryPose(model, grasp, scene, x, y, offset_deg, o));
                if (progress && !progress(static_cast<int>(map.poses.size()), total)) {
                    map.complete = false;
                    return map;
                }
            }
    return map;
}

nlohmann::json reachabilityToJson(const ReachabilityMap& map) {
    nlohmann::json poses = nlohmann::json::array();
    for (const ReachabilityPose& p : map.poses)
        poses.push_back({{"x", p.x_m},
                         {"y", p.y_m},
                         {"yaw_offset_deg", p.yaw_offset_deg},
                         {"held", p.held},
                         {"outcome", p.outcome},
                         {"detail", p.detail},
                         {"arm", p.arm}});
    const Eigen::Vector3d t = map.X_WO_demonstrated.translation();
    const ReachabilityOptions& o = map.options;
    return {{"format", "grasp-studio-reachability"},
            {"version", 1},
            {"object", map.object},
            {"human_type", map.human_type},
            {"robot_type", map.robot_type},
            {"demonstrated_at", {{"x", t.x()}, {"y", t.y()}, {"yaw_deg", yawOf(map.X_WO_demonstrated) * 180.0 / M_PI}}},
            {"grid",
             {{"x_min", o.x_min_m},
              {"x_max", o.x_max_m},
              {"y_min", o.y_min_m},
              {"y_max", o.y_max_m},
              {"step", o.step_m},
              {"columns", map.columns},
              {"rows", map.rows},
              {"yaw_offsets_deg", o.yaw_offsets_deg}}},
            {"simulated", o.simulate},
            {"complete", map.complete},
            {"held", map.held()},
            {"poses_tried", map.poses.size()},
            {"outcomes", map.outcomes()},
            {"poses", poses}};
}

namespace {
const cv::Scalar kHeld(60, 170, 60), kSome(40, 180, 230), kNone(60, 60, 200), kInk(40, 40, 40);
}  // namespace

void drawReachabilityMap(const ReachabilityMap& map, const std::filesystem::path& png) {
    // x_W runs up the picture and y_W to the left, as seen standing behind HIRO.
    const int cell = 36, margin = 62, legend_w = 330;
    const int grid_w = map.rows * cell, grid_h = map.columns * cell;
    cv::Mat image(grid_h + 2 * margin, grid_w + 2 * margin + legend_w, CV_8UC3, cv::Scalar(250, 250, 250));
    const ReachabilityOptions& o = map.options;
    auto pixel = [&](double x, double y) {
        const double u = margin + (o.y_max_m - y) / o.step_m * cell + cell / 2.0;
        const double v = margin + (o.x_max_m - x) / o.step_m * cell + cell / 2.0;
        return cv::Point(static_cast<int>(std::lround(u)), static_cast<int>(std::lround(v)));
    };
    for (const ReachabilityMap::Cell& at : map.cells()) {
        const cv::Point c = pixel(at.x_m, at.y_m);
        const cv::Scalar colour = at.held == at.turns ? kHeld : at.held > 0 ? kSome : kNone;
        cv::rectangle(image, c - cv::Point(cell / 2 - 1, cell / 2 - 1), c + cv::Point(cell / 2 - 1, cell / 2 - 1),
                      colour, cv::FILLED);
        if (at.turns > 1)
            cv::putText(image, std::to_string(at.held), c + cv::Point(-5, 5), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                        cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    }
    // Each row's x and every other column's y at the cells' centres, and the demonstrated pose.
    for (int c = 0; c < map.columns; ++c) {
        const double x = o.x_min_m + c * o.step_m;
        cv::putText(image, formatText("x %.2f", x), cv::Point(2, pixel(x, o.y_max_m).y + 4), cv::FONT_HERSHEY_SIMPLEX,
                    0.36, kInk, 1, cv::LINE_AA);
    }
    for (int r = 0; r<map.rows; r += map.rows> 7 ? 2 : 1) {
        const double y = o.y_min_m + r * o.step_m;
        cv::putText(image, formatText("%.2f", y), cv::Point(pixel(o.x_min_m, y).x - 14, grid_h + margin + 18),
                    cv::FONT_HERSHEY_SIMPLEX, 0.36, kInk, 1, cv::LINE_AA);
    }
    cv::putText(image, "y (m, left of HIRO)", cv::Point(margin, grid_h + margin + 40), cv::FONT_HERSHEY_SIMPLEX, 0.42,
                kInk, 1, cv::LINE_AA);
    const Eigen::Vector3d demo = map.X_WO_demonstrated.translation();
    const cv::Point d = pixel(demo.x(), demo.y());
    cv::drawMarker(image, d, kInk, cv::MARKER_CROSS, 16, 2);
    cv::putText(image, "demonstrated", d + cv::Point(8, -8), cv::FONT_HERSHEY_SIMPLEX, 0.38, kInk, 1, cv::LINE_AA);

    // Legend: title, colours, outcome counts.
    int lx = grid_w + 2 * margin, ly = margin;
    auto text = [&](const std::string& s, double scale = 0.42) {
        cv::putText(image, s, cv::Point(lx, ly), cv::FONT_HERSHEY_SIMPLEX, scale, kInk, 1, cv::LINE_AA);
        ly += 20;
    };
    text(formatText("%s, human type %d (robot %d)", map.object.empty() ? "object" : map.object.c_str(), map.human_type,
                    map.robot_type),
         0.5);
    text(formatText("held at %d of %zu poses (%s)", map.held(), map.poses.size(),
                    o.simulate ? "kinematic sim" : "safe plans"));
    text(formatText("%.0f cm grid, each cell turned by", 100.0 * o.step_m));
    std::string yaws;
    for (double y : o.yaw_offsets_deg) yaws += (yaws.empty() ? "" : ", ") + formatText("%+.0f", y);
    text("  " + yaws + " deg from the demonstration");
    ly += 6;
    for (const auto& [colour, label] :
         {std::pair{kHeld, "held at every turn"}, std::pair{kSome, "held at some"}, std::pair{kNone, "held at none"}}) {
        cv::rectangle(image, cv::Point(lx, ly - 12), cv::Point(lx + 14, ly + 2), colour, cv::FILLED);
        lx += 20;
        text(label);
        lx -= 20;
    }
    ly += 6;
    for (const auto& [outcome, count] : map.outcomes()) text(formatText("%4d  %s", count, outcome.c_str()));
    writeImageFileAtomic(png, image);
}

}  // namespace grasp::pipeline
