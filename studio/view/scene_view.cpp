#include "view/scene_view.h"

#include <algorithm>
#include <cmath>

#include "robot/gripper.h"
#include "view/robot_drawing.h"

namespace grasp::studio {

SceneView::SceneView()
    : renderer_(std::make_unique<render::Renderer>(640, 480)), cloud_(std::make_unique<render::GpuPointCloud>()) {}

void SceneView::uploadFrame(const Document& doc) {
    std::vector<Eigen::Vector3f> points;
    std::vector<cv::Vec3b> colors;
    if (doc.playback.frame()) {
        const cv::Mat& color = doc.playback.frame()->color;
        const auto& cloud = doc.playback.cloudW();
        points = cloud.points;
        colors.resize(points.size());
        for (int v = 0; v < cloud.height; ++v) {
            const auto* row = color.ptr<cv::Vec3b>(v);
            std::copy(row, row + cloud.width, colors.begin() + static_cast<long>(v) * cloud.width);
        }
    }
    cloud_->upload(points, colors);
    uploaded_revision_ = doc.playback.frameRevision();
}

void SceneView::render(const Document& doc, int width, int height) {
    if (doc.playback.frameRevision() != uploaded_revision_) uploadFrame(doc);
    width = std::max(width, 8);
    height = std::max(height, 8);
    renderer_->begin(doc.camera.view(width, height));

    const project::WorkArea area = doc.project() ? doc.project()->work_area : project::WorkArea{};
    if (options.show_grid) {
        const Eigen::Vector3d c = 0.5 * (area.min_W + area.max_W);
        renderer_->drawGrid(static_cast<float>(area.min_W.z()), 1.0f, 0.1f, Eigen::Vector2f(c.x(), c.y()));
    }
    renderer_->drawPoints(*cloud_, options.point_size_px);
    if (options.show_work_area) {
        Eigen::Isometry3d X_WA = Eigen::Isometry3d::Identity();
        X_WA.translation() = 0.5 * (area.min_W + area.max_W);
        renderer_->drawBoxWire(X_WA, (area.max_W - area.min_W).cast<float>(), {0.95f, 0.8f, 0.25f});
    }
    if (const auto& o = doc.observation.observation(); o && o->status == perception::ObservationStatus::Ok) {
        // The centroid track: green during the approach, orange afterwards; the current frame's
        // centroid as a small box; the contact candidates' box in red; the table plane's outline.
        // Drawn over the cloud, so the hand's own points never hide them.
        renderer_->setDepthTest(false);
        std::vector<render::LineVertex> track;
        const Eigen::Vector3f approach(0.3f, 0.95f, 0.4f), after(1.0f, 0.6f, 0.2f);
        for (size_t i = 1; i < o->track.size(); ++i) {
            const auto& a = o->track[i - 1];
            const auto& b = o->track[i];
            const Eigen::Vector3f c = b.frame <= o->approach_end_frame ? approach : after;
            track.push_back({a.centroid_W.cast<float>(), c});
            track.push_back({b.centroid_W.cast<float>(), c});
        }
        renderer_->drawLines(track);
        for (const auto& h : o->track) {
            if (h.frame != doc.playback.frameIndex()) continue;
            Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
            X.translation() = h.centroid_W;
            renderer_->drawBoxSolid(X, Eigen::Vector3f::Constant(0.012f), {1.0f, 1.0f, 0.3f});
        }
        if (o->contact_count > 0) {
            Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
            X.translation() = 0.5 * (o->contact_min_W + o->contact_max_W);
            renderer_->drawBoxWire(X, (o->contact_max_W - o->contact_min_W).cast<float>(), {1.0f, 0.25f, 0.25f});
        }
        const double table_z = area.min_W.z();  // outline the fitted plane where it crosses the work area
        const Eigen::Vector3d n = o->table_W.normal;
        if (std::abs(n.z()) > 0.5) {
            std::vector<Eigen::Vector3f> outline;
            for (const auto& xy :
                 {Eigen::Vector2d(area.min_W.x(), area.min_W.y()), Eigen::Vector2d(area.max_W.x(), area.min_W.y()),
                  Eigen::Vector2d(area.max_W.x(), area.max_W.y()), Eigen::Vector2d(area.min_W.x(), area.max_W.y()),
                  Eigen::Vector2d(area.min_W.x(), area.min_W.y())}) {
                // n . p + d = 0 solved for z at (x, y).
                const double z = -(o->table_W.offset + n.x() * xy.x() + n.y() * xy.y()) / n.z();
                outline.emplace_back(float(xy.x()), float(xy.y()), float(std::isfinite(z) ? z : table_z));
            }
            renderer_->drawPolyline(outline, {0.4f, 0.7f, 1.0f});
        }
        renderer_->setDepthTest(true);
    }
    if (options.show_reachability) drawReachability(doc);
    if (options.show_robot) drawRobot(doc);
    if (options.show_mapping) drawMapping(doc);
    if (options.show_frames) {
        renderer_->drawTriad(Eigen::Isometry3d::Identity(), 0.15f);
        if (doc.playback.recording()) renderer_->drawTriad(doc.playback.recording()->info().X_WC, 0.08f);
    }
    renderer_->finish();
}

void SceneView::drawMapping(const Document& doc) {
    const auto& g = doc.grasp.mapping();
    if (!g) return;
    // The gripper at the target, opened to the grasp width (solid, so it sits in the scene).
    const Eigen::Isometry3d X_WL = g->X_WT * robot::X_LG().inverse();
    drawGripper(*renderer_, X_WL, g->width_m, {0.2f, 0.75f, 0.85f});
    // Over the cloud: the fitted line from the track's start through the approach frame to the
    // target, C1 and C2, and the approach and target triads.
    renderer_->setDepthTest(false);
    const Eigen::Vector3d p = g->line.point_W, d = g->line.direction_W.normalized();
    const double s0 = -0.5 * g->line.extent_m - 0.02;
    const double s1 = std::max(0.5 * g->line.extent_m, (g->X_WT.translation() - p).dot(d)) + 0.02;
    const Eigen::Vector3f magenta(1.0f, 0.3f, 0.9f);
    renderer_->drawLines({{(p + s0 * d).cast<float>(), magenta}, {(p + s1 * d).cast<float>(), magenta}});
    for (const auto& [c, color] : {std::pair{g->c1_W, Eigen::Vector3f(1.0f, 0.9f, 0.2f)},
                                   std::pair{g->c2_W, Eigen::Vector3f(1.0f, 0.55f, 0.1f)}}) {
        Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
        X.translation() = c;
        renderer_->drawBoxSolid(X, Eigen::Vector3f::Constant(0.01f), color);
    }
    renderer_->drawLines({{g->c1_W.cast<float>(), {1.0f, 0.9f, 0.2f}}, {g->c2_W.cast<float>(), {1.0f, 0.55f, 0.1f}}});
    renderer_->drawTriad(g->X_WA, 0.07f);
    renderer_->drawTriad(g->X_WT, 0.07f);
    renderer_->setDepthTest(true);
}

void SceneView::drawReachability(const Document& doc) {
    const auto& map = doc.grasp.reachability();
    if (!map) return;
    const pipeline::ReachabilityOptions& o = map->options;
    // On the table top where the object stood (its origin is on the table), just above it.
    const double z = map->X_WO_demonstrated.translation().z() + 0.002;
    const double half = 0.42 * o.step_m;
    // Over the cloud, as the track is (the table's noisy points would cut through solid tiles): each
    // cell's outline and a small marker at its centre, which hide little of the objects.
    renderer_->setDepthTest(false);
    for (const pipeline::ReachabilityMap::Cell& cell : map->cells()) {
        const Eigen::Vector3f colour = cell.held == cell.turns ? Eigen::Vector3f(0.25f, 0.85f, 0.3f)
                                       : cell.held > 0         ? Eigen::Vector3f(1.0f, 0.8f, 0.2f)
                                                               : Eigen::Vector3f(0.95f, 0.25f, 0.25f);
        const double x = cell.x_m, y = cell.y_m;
        std::vector<Eigen::Vector3f> outline;
        for (const auto& [dx, dy] :
             {std::pair{-1, -1}, std::pair{1, -1}, std::pair{1, 1}, std::pair{-1, 1}, std::pair{-1, -1}})
            outline.emplace_back(float(x + dx * half), float(y + dy * half), float(z));
        renderer_->drawPolyline(outline, colour);
        Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
        X.translation() = Eigen::Vector3d(x, y, z);
        renderer_->drawBoxSolid(X, Eigen::Vector3f(0.012f, 0.012f, 0.003f), colour);
    }
    renderer_->setDepthTest(true);
}

void SceneView::drawRobot(const Document& doc) {
    const auto& plan = doc.grasp.plan();
    const robot::HiroModel* model = doc.grasp.robotModel();
    if (!plan || !model) return;
    robot::ArmJoints left = robot::initPose(robot::Arm::Left), right = robot::initPose(robot::Arm::Right);
    double left_w = robot::kHandOpenWidthM, right_w = robot::kHandOpenWidthM;
    const double t = doc.grasp.planTime();
    (plan->arm == robot::Arm::Left ? left : right) = robot::jointsAt(*plan, t);
    (plan->arm == robot::Arm::Left ? left_w : right_w) = robot::gripperWidthAt(*plan, t);
    drawHiro(*renderer_, *model, left, right, left_w, right_w);
}

}  // namespace grasp::studio
