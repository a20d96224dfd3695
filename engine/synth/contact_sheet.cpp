#include "synth/contact_sheet.h"

#include <string>

#include <opencv2/imgproc.hpp>

#include "geometry/triangle_mesh.h"
#include "grasp/grasp_types.h"
#include "render/renderer.h"
#include "synth/demonstration.h"

namespace grasp::synth {

using handpose::forearmDirection;
using handpose::handOrientation;
using handpose::HandPose;
using handpose::HandShape;
using handpose::PosedHand;
using handpose::preGraspAngles;
namespace {

void label(cv::Mat& tile, const std::string& text) {
    cv::rectangle(tile, cv::Rect(0, 0, tile.cols, 22), cv::Scalar(30, 30, 30), cv::FILLED);
    cv::putText(tile, text, cv::Point(6, 16), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(235, 235, 235), 1,
                cv::LINE_AA);
}

void drawHand(render::Renderer& r, const PosedHand& hand, const HandShape& shape) {
    geometry::TriangleMesh skin = hand.skinMesh(), sleeve = hand.sleeveMesh();
    skin.colors.assign(skin.vertices.size(), shape.skin);
    sleeve.colors.assign(sleeve.vertices.size(), shape.sleeve);
    r.drawMesh(render::GpuMesh(skin), Eigen::Isometry3d::Identity());
    r.drawMesh(render::GpuMesh(sleeve), Eigen::Isometry3d::Identity());
}

}  // namespace

cv::Mat renderContactSheet(int tw, int th) {
    const int columns = 5;
    const auto cases = paperCases();
    const int rows = (9 + columns - 1) / columns + (static_cast<int>(cases.size()) + columns - 1) / columns;
    cv::Mat sheet(rows * th, columns * tw, CV_8UC3, cv::Scalar(20, 20, 20));
    render::Renderer renderer(tw, th);
    const TableScene scene;
    HandShape shape;
    auto tileAt = [&](int index) { return sheet(cv::Rect((index % columns) * tw, (index / columns) * th, tw, th)); };

    // The nine pre-grasp poses, each seen from behind and above the robot's right shoulder, as the
    // head camera would see an approaching hand.
    for (int t = 1; t <= 9; ++t) {
        HandPose pose = preGraspAngles(t);
        pose.X_WH.linear() = handOrientation(t);
        pose.forearm_dir_W = forearmDirection(t);
        pose.X_WH.translation() = Eigen::Vector3d(0.36, 0.0, 0.0);
        const PosedHand hand(shape, pose);
        // Seen from where the head camera is, as it would see the approaching hand.
        const Eigen::Vector3d center = hand.graspCenterW();
        const Eigen::Vector3d eye = center + 0.40 * (HeadCamera().X_WC().translation() - center).normalized();
        render::CameraView view = render::OrbitCamera().view(tw, th);
        view.X_WC = render::lookAt(eye, center);
        renderer.begin(view, {0.5f, 0.52f, 0.55f});
        drawHand(renderer, hand, shape);
        renderer.finish();
        cv::Mat tile = renderer.readColor();
        label(tile, "type " + std::to_string(t) + ": approach " + grasping::groupName(grasping::approachGroup(t)) +
                        ", wrist " + (t % 3 == 1 ? "neutral" : (t % 3 == 2 ? "+90" : "-90")) + ", robot " +
                        std::to_string(grasping::robotType(t)));
        tile.copyTo(tileAt(t - 1));
    }

    // The paper's cases in their final grasps.
    const int first = ((9 + columns - 1) / columns) * columns;
    for (size_t i = 0; i < cases.size(); ++i) {
        const auto& [name, type] = cases[i];
        const ObjectModel object = makeObject(name);
        const Eigen::Isometry3d X_WO = objectPoseW({0.36, 0.0, 0.0}, scene);
        const FinalGrasp grasp = planFinalGrasp(object, X_WO, type, shape, 1, 0.0);
        const PosedHand hand(shape, grasp.final_pose);
        render::OrbitCamera cam;
        cam.target_W = X_WO * Eigen::Vector3d(0, 0, 0.06);
        cam.distance_m = 0.6;
        cam.yaw_deg = 210.0;
        cam.pitch_deg = 35.0;
        renderer.begin(cam.view(tw, th), {0.5f, 0.52f, 0.55f});
        geometry::TriangleMesh mesh = object.mesh();
        renderer.drawMesh(render::GpuMesh(mesh), X_WO);
        renderer.drawMesh(render::GpuMesh(markerQuad(object.marker), markerTexture(object.marker)), X_WO);
        drawHand(renderer, hand, shape);
        renderer.finish();
        cv::Mat tile = renderer.readColor();
        char text[96];
        std::snprintf(text, sizeof(text), "%s, type %d (robot %d), inside %.1f mm", name.c_str(), type,
                      grasping::robotType(type), 1000.0 * grasp.max_interpenetration_m);
        label(tile, text);
        tile.copyTo(tileAt(first + static_cast<int>(i)));
    }
    return sheet;
}

}  // namespace grasp::synth
