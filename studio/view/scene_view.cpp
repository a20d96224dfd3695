#include "view/scene_view.h"

#include <algorithm>

namespace grasp::studio {

SceneView::SceneView()
    : renderer_(std::make_unique<render::Renderer>(640, 480)), cloud_(std::make_unique<render::GpuPointCloud>()) {}

void SceneView::uploadFrame(const Document& doc) {
    std::vector<Eigen::Vector3f> points;
    std::vector<cv::Vec3b> colors;
    if (doc.frame()) {
        const cv::Mat& color = doc.frame()->color;
        const auto& cloud = doc.cloudW();
        points = cloud.points;
        colors.resize(points.size());
        for (int v = 0; v < cloud.height; ++v) {
            const auto* row = color.ptr<cv::Vec3b>(v);
            std::copy(row, row + cloud.width, colors.begin() + static_cast<long>(v) * cloud.width);
        }
    }
    cloud_->upload(points, colors);
    uploaded_revision_ = doc.frameRevision();
}

void SceneView::render(const Document& doc, int width, int height) {
    if (doc.frameRevision() != uploaded_revision_) uploadFrame(doc);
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
    if (options.show_frames) {
        renderer_->drawTriad(Eigen::Isometry3d::Identity(), 0.15f);
        if (doc.recording()) renderer_->drawTriad(doc.recording()->info().X_WC, 0.08f);
    }
    renderer_->finish();
}

}  // namespace grasp::studio
