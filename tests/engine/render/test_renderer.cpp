// The renderer against analytic geometry: metric depth of a plane, the silhouette area of a cube
// against the convex hull of its projected corners, pixel registration with the pinhole model,
// and exact colours read back.
#include <cmath>
#include <cstdlib>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/errors.h"
#include "geometry/triangle_mesh.h"
#include "render/gl_context.h"
#include "render/framebuffer.h"
#include "render/renderer.h"
#include "render/texture.h"
#include "support/egl_fixture.h"

using namespace grasp;
using namespace grasp::render;

namespace {

class RendererTest : public test::EglTest {
protected:
    static CameraView kinectView() {
        CameraView view;
        view.intrinsics = rgbd::PinholeIntrinsics::kinectV1();
        view.X_WC.linear() = (Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()) *
                              Eigen::AngleAxisd(-2.0, Eigen::Vector3d::UnitX()))
                                 .toRotationMatrix();
        view.X_WC.translation() = Eigen::Vector3d(0.2, -0.1, 0.8);
        return view;
    }
};

// The pose in W of a frame F given in the camera frame: X_WF = X_WC * X_CF.
Eigen::Isometry3d inCamera(const CameraView& view, const Eigen::Vector3d& p_CF,
                           const Eigen::Matrix3d& R_CF = Eigen::Matrix3d::Identity()) {
    Eigen::Isometry3d X_CF = Eigen::Isometry3d::Identity();
    X_CF.linear() = R_CF;
    X_CF.translation() = p_CF;
    return view.X_WC * X_CF;
}

}  // namespace

TEST_F(RendererTest, DepthOfAPlaneAtOneMetre) {
    const CameraView view = kinectView();
    Renderer renderer(view.intrinsics.width, view.intrinsics.height);
    renderer.begin(view);
    // A slab facing the camera whose near face lies at z_C = 1.000 m.
    const double thickness = 0.02;
    renderer.drawBoxSolid(inCamera(view, {0, 0, 1.0 + thickness / 2}), Eigen::Vector3f(5.f, 5.f, float(thickness)),
                          {0.5f, 0.5f, 0.5f});
    renderer.finish();
    const cv::Mat depth = renderer.readDepth();
    ASSERT_EQ(depth.type(), CV_32FC1);
    ASSERT_EQ(depth.cols, 640);
    ASSERT_EQ(depth.rows, 480);
    double lo, hi;
    cv::minMaxLoc(depth, &lo, &hi);
    EXPECT_NEAR(lo, 1.000, 0.001);
    EXPECT_NEAR(hi, 1.000, 0.001);
}

TEST_F(RendererTest, CubeSilhouetteMatchesTheAnalyticProjection) {
    const CameraView view = kinectView();
    Renderer renderer(view.intrinsics.width, view.intrinsics.height);
    const Eigen::Matrix3d R_CB = (Eigen::AngleAxisd(0.6, Eigen::Vector3d(1, 2, 3).normalized())).toRotationMatrix();
    const Eigen::Vector3d p_CB(0.06, -0.04, 1.1);
    const double edge = 0.2;
    renderer.begin(view);
    renderer.drawBoxSolid(inCamera(view, p_CB, R_CB), Eigen::Vector3f::Constant(float(edge)), {0.8f, 0.3f, 0.2f});
    renderer.finish();
    const cv::Mat depth = renderer.readDepth();
    const double rendered = cv::countNonZero(depth > 0.0f);

    // The silhouette of a convex body is the convex hull of its projected corners.
    std::vector<cv::Point2f> corners;
    for (int i = 0; i < 8; ++i) {
        const Eigen::Vector3d c_B(i & 1 ? edge / 2 : -edge / 2, i & 2 ? edge / 2 : -edge / 2,
                                  i & 4 ? edge / 2 : -edge / 2);
        const Eigen::Vector2d uv = view.intrinsics.project(R_CB * c_B + p_CB);
        corners.emplace_back(float(uv.x()), float(uv.y()));
    }
    std::vector<cv::Point2f> hull;
    cv::convexHull(corners, hull);
    const double analytic = cv::contourArea(hull);
    ASSERT_GT(analytic, 5000.0);
    EXPECT_NEAR(rendered / analytic, 1.0, 0.01) << "rendered " << rendered << " px, analytic " << analytic << " px";
}

TEST_F(RendererTest, PixelsLandWhereThePinholeModelPutsThem) {
    const CameraView view = kinectView();
    Renderer renderer(view.intrinsics.width, view.intrinsics.height);
    for (const Eigen::Vector3d& p_CF :
         {Eigen::Vector3d(0.0, 0.0, 1.0), Eigen::Vector3d(-0.3, 0.2, 1.3), Eigen::Vector3d(0.25, -0.15, 0.9)}) {
        renderer.begin(view);
        // A small square facing the camera: its image is an axis-aligned square centred on p_CF's pixel.
        renderer.drawBoxSolid(inCamera(view, p_CF), Eigen::Vector3f(0.03f, 0.03f, 0.001f), {1, 1, 1});
        renderer.finish();
        const cv::Moments m = cv::moments(renderer.readDepth() > 0.0f, true);
        ASSERT_GT(m.m00, 50.0);
        const Eigen::Vector2d expected = view.intrinsics.project(p_CF + Eigen::Vector3d(0, 0, -0.0005));
        EXPECT_NEAR(m.m10 / m.m00, expected.x(), 0.5);
        EXPECT_NEAR(m.m01 / m.m00, expected.y(), 0.5);
    }
}

TEST_F(RendererTest, ColoursReadBackExactlyInBgrOrder) {
    const CameraView view = kinectView();
    Renderer renderer(64, 48);
    CameraView small = view;
    small.intrinsics = {64, 48, 52.5, 52.5, 31.5, 23.5};
    GpuMesh quad(geometry::makeBox(Eigen::Vector3f(2.f, 2.f, 0.01f)));
    renderer.begin(small, {0.f, 0.f, 0.f});
    renderer.drawMesh(quad, inCamera(small, {0, 0, 1}), {1.0f, 0.5f, 0.25f}, /*lit=*/false);
    renderer.finish();
    const cv::Mat color = renderer.readColor();
    ASSERT_EQ(color.type(), CV_8UC3);
    const cv::Vec3b px = color.at<cv::Vec3b>(24, 32);
    // Mesh vertex colour (0.8 default) times the tint.
    EXPECT_NEAR(px[2], 0.8 * 1.0 * 255, 1.0);   // red
    EXPECT_NEAR(px[1], 0.8 * 0.5 * 255, 1.0);   // green
    EXPECT_NEAR(px[0], 0.8 * 0.25 * 255, 1.0);  // blue
}

TEST_F(RendererTest, PointsAndLinesDrawWhereExpected) {
    CameraView view;
    view.intrinsics = {64, 48, 52.5, 52.5, 31.0, 23.0};  // the optical axis through pixel (31, 23)'s centre
    Renderer renderer(64, 48);
    GpuPointCloud cloud;
    // One point on the optical axis at 2 m, in W = C here.
    cloud.upload({Eigen::Vector3f(0, 0, 2.0f), Eigen::Vector3f(NAN, NAN, NAN)},
                 {cv::Vec3b(0, 0, 255), cv::Vec3b(0, 255, 0)});
    EXPECT_EQ(cloud.size(), 1) << "NaN points are skipped";
    renderer.begin(view, {0, 0, 0});
    renderer.drawPoints(cloud, 1.0f);
    renderer.finish();
    const cv::Mat depth = renderer.readDepth();
    EXPECT_EQ(cv::countNonZero(depth > 0.0f), 1);
    EXPECT_NEAR(depth.at<float>(23, 31), 2.0f, 1e-4);
    EXPECT_EQ(renderer.readColor().at<cv::Vec3b>(23, 31), cv::Vec3b(0, 0, 255));
}

// What the renderer cannot draw is a RenderError naming the object and its size or type, which the
// CLI and the studio catch at the top like the other typed errors.
TEST_F(RendererTest, WhatItCannotDrawIsARenderErrorThatSaysWhat) {
    auto message = [](auto&& make) -> std::string {
        try {
            make();
        } catch (const RenderError& e) {
            return e.what();
        }
        return "(no RenderError)";
    };
    EXPECT_NE(message([] { Framebuffer(0, 48, false); }).find("0x48"), std::string::npos);
    EXPECT_NE(message([] { Texture2D(cv::Mat(4, 4, CV_16UC1, cv::Scalar(0))); }).find("type 2"), std::string::npos);
    GpuPointCloud cloud;
    const std::string counts =
        message([&] { cloud.upload({Eigen::Vector3f(0, 0, 1), Eigen::Vector3f(0, 0, 2)}, {cv::Vec3b(0, 0, 255)}); });
    EXPECT_NE(counts.find("2 points has 1 colours"), std::string::npos) << counts;
}
