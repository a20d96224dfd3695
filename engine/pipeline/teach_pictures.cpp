#include "pipeline/teach_pictures.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "core/errors.h"
#include "core/format.h"
#include "core/image_file.h"
#include "robot/gripper.h"

namespace fs = std::filesystem;

namespace grasp::pipeline {
namespace {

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
        if (!label.empty())
            cv::putText(image_, label, px + cv::Point(5, -5), cv::FONT_HERSHEY_SIMPLEX, 0.45, bgr, 1, cv::LINE_AA);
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
    void save(const fs::path& path) const { writeImageFileAtomic(path, image_); }

private:
    rgbd::RecordingInfo info_;
    cv::Mat image_;
};

}  // namespace

void drawObservationPicture(const CameraImage& shown, int shown_frame, const std::string& demonstration,
                            const DemonstrationObservation& d, const fs::path& file) {
    const perception::Observation& o = d.observation;
    Overlay img(shown.info, shown.color.clone());
    for (size_t i = 1; i < o.track.size(); ++i) {
        const auto &a = o.track[i - 1], &b = o.track[i];
        img.line(a.centroid_W, b.centroid_W,
                 b.frame <= o.approach_end_frame ? cv::Scalar(0, 200, 255) : cv::Scalar(255, 0, 255));
    }
    if (o.contact_count > 0) img.box(o.contact_min_W, o.contact_max_W, {0, 255, 0});
    img.text(demonstration + ": observe, frame " + std::to_string(shown_frame) + " (approach end)", 0);
    img.text("track: approach (orange), final grasp (magenta); contact candidates (green)", 1);
    if (d.recognition)
        img.text("recognised type " + d.recognition->label + " -> robot type " +
                     std::to_string(d.recognition->robot_type),
                 2);
    img.save(file);
}

void drawMappingPicture(const CameraImage& shown, const std::string& demonstration, const grasping::MappingInput& in,
                        const grasping::GraspMapping& g, const fs::path& file) {
    Overlay img(shown.info, shown.color.clone());
    img.line(g.line.point_W - 0.15 * g.line.direction_W, g.line.point_W + 0.15 * g.line.direction_W, {255, 255, 0});
    img.box(in.candidates_W.min, in.candidates_W.max, {0, 255, 0});
    img.triad(g.X_WA);
    img.triad(g.X_WT);
    img.gripper(g.X_WT * robot::X_LGForWidth(g.width_m).inverse(), g.width_m, {255, 255, 255});
    img.dot(g.c1_W, {0, 0, 255}, 4, "C1");
    img.dot(g.c2_W, {255, 0, 0}, 4, "C2");
    img.text(demonstration + ": map (" + grasping::modeName(g.mode) + "), robot type " + std::to_string(g.robot_type) +
                 ", W = " + formatFigure(1000.0 * g.width_m, "%.1f") + " mm",
             0);
    img.text("approach line (cyan), approach and target frames, gripper at the target", 1);
    img.save(file);
}

void drawPlanPicture(const CameraImage& scene, const std::string& caption, const robot::HiroModel& model,
                     const robot::Plan& plan, const dispatch::SimResult& sim, const fs::path& file) {
    Overlay img(scene.info, scene.color.clone());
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
    img.text(caption + ": " + robot::armName(plan.arm) + " arm, " + formatFigure(plan.duration_s(), "%.1f") + " s, " +
                 (plan.safe() ? "checks pass" : "REFUSED: " + plan.refusal()),
             0);
    img.text(plan.safe() ? (sim.ok ? "sim: " + sim.summary : "sim FAILED: " + sim.summary) : "", 1);
    img.save(file);
}

}  // namespace grasp::pipeline
