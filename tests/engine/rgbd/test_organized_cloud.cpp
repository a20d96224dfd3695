// Depth back-projection against analytic geometry: a plane at a known pose in W, seen by a camera at
// a known pose, rendered analytically into a millimetre depth image and back-projected.
#include <cmath>

#include <gtest/gtest.h>

#include "core/errors.h"
#include "rgbd/organized_cloud.h"

using namespace grasp;
using namespace grasp::rgbd;

namespace {

Eigen::Isometry3d cameraPose() {
    Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
    // Looking down and forward, turned a little: every rotation axis is exercised.
    X_WC.linear() = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                     Eigen::AngleAxisd(-2.2, Eigen::Vector3d::UnitX()) *
                     Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()))
                        .toRotationMatrix();
    X_WC.translation() = Eigen::Vector3d(0.1, -0.05, 0.7);
    return X_WC;
}

// Renders the plane n . p_W = d analytically into a millimetre depth image seen from X_WC.
cv::Mat renderPlaneDepth(const PinholeIntrinsics& K, const Eigen::Isometry3d& X_WC, const Eigen::Vector3d& n, double d,
                         int* hits) {
    cv::Mat depth(K.height, K.width, CV_16UC1, cv::Scalar(0));
    *hits = 0;
    for (int v = 0; v < K.height; ++v)
        for (int u = 0; u < K.width; ++u) {
            const Eigen::Vector3d ray_W = X_WC.linear() * K.backProject(u, v, 1.0);  // z_C = 1
            const double denom = n.dot(ray_W);
            if (std::abs(denom) < 1e-9) continue;
            const double z = (d - n.dot(X_WC.translation())) / denom;  // z_C of the hit
            if (z <= 0.3 || z > 6.0) continue;
            depth.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(std::lround(z * 1000.0));
            ++*hits;
        }
    return depth;
}

}  // namespace

// A plane facing the camera at exactly 1.000 m (so millimetres hold it without rounding), with the
// camera at a general pose in W: every point must lie on the plane in W.
TEST(OrganizedCloud, FrontoParallelPlaneLandsOnThePlaneInW) {
    const PinholeIntrinsics K = PinholeIntrinsics::kinectV1();
    const Eigen::Isometry3d X_WC = cameraPose();
    const Eigen::Vector3d n = X_WC.linear().col(2);  // z_C in W
    const double d = n.dot(X_WC * Eigen::Vector3d(0, 0, 1.0));
    int hits = 0;
    const cv::Mat depth = renderPlaneDepth(K, X_WC, n, d, &hits);
    ASSERT_EQ(hits, K.width * K.height);
    const OrganizedCloud cloud = depthToCloudW(depth, K, 0.001, X_WC);
    double worst = 0.0;
    for (const auto& p : cloud.points) worst = std::max(worst, std::abs(n.dot(p.cast<double>()) - d));
    EXPECT_LE(worst, 0.0005) << "largest distance from the plane, metres";
}

// A tilted plane: millimetre rounding moves each point along its ray by up to 0.5 mm in z_C, i.e. by
// 0.5 mm * |n . ray| off the plane, where ray = (x/z, y/z, 1); nothing beyond that is allowed.
TEST(OrganizedCloud, TiltedPlaneIsOffOnlyByTheMillimetreRounding) {
    const PinholeIntrinsics K = PinholeIntrinsics::kinectV1();
    const Eigen::Isometry3d X_WC = cameraPose();
    const Eigen::Vector3d n = Eigen::Vector3d(0.1, -0.2, 1.0).normalized();
    const double d = -0.1;
    int hits = 0;
    const cv::Mat depth = renderPlaneDepth(K, X_WC, n, d, &hits);
    ASSERT_GT(hits, K.width * K.height / 2) << "the plane should fill most of the view";

    const OrganizedCloud cloud = depthToCloudW(depth, K, 0.001, X_WC);
    ASSERT_EQ(cloud.width, K.width);
    ASSERT_EQ(cloud.height, K.height);
    EXPECT_EQ(cloud.validCount(), hits);
    double worst_excess = -1.0, worst = 0.0;
    for (int v = 0; v < K.height; ++v)
        for (int u = 0; u < K.width; ++u) {
            const Eigen::Vector3f& p = cloud.at(u, v);
            if (!OrganizedCloud::isValid(p)) continue;
            const double off = std::abs(n.dot(p.cast<double>()) - d);
            const double bound = 0.0005 * std::abs(n.dot(X_WC.linear() * K.backProject(u, v, 1.0))) + 1e-6;
            worst = std::max(worst, off);
            worst_excess = std::max(worst_excess, off - bound);
        }
    EXPECT_LE(worst_excess, 0.0) << "a point lies further off the plane than rounding explains";
    EXPECT_LE(worst, 0.0006);

    // The same cloud in C, moved by X_WC, is the cloud in W.
    const OrganizedCloud in_C = depthToCloudC(depth, K, 0.001);
    const OrganizedCloud moved = transformCloud(in_C, X_WC);
    for (size_t i = 0; i < moved.points.size(); i += 997) {
        if (!OrganizedCloud::isValid(moved.points[i])) continue;
        EXPECT_LT((moved.points[i] - cloud.points[i]).norm(), 1e-5);
    }
}

TEST(OrganizedCloud, PixelGeometryFollowsTheIntrinsics) {
    const PinholeIntrinsics K = PinholeIntrinsics::kinectV1();
    cv::Mat depth(K.height, K.width, CV_16UC1, cv::Scalar(0));
    depth.at<std::uint16_t>(100, 400) = 1500;
    const OrganizedCloud cloud = depthToCloudC(depth, K, 0.001);
    EXPECT_EQ(cloud.validCount(), 1);
    const Eigen::Vector3f p = cloud.at(400, 100);
    EXPECT_NEAR(p.z(), 1.5, 1e-6);
    EXPECT_NEAR(p.x(), (400 - 319.5) / 525.0 * 1.5, 1e-6);
    EXPECT_NEAR(p.y(), (100 - 239.5) / 525.0 * 1.5, 1e-6);
    EXPECT_TRUE(std::isnan(cloud.at(0, 0).z())) << "0 means no reading";
    // Projecting back lands on the pixel.
    const Eigen::Vector2d uv = K.project(p.cast<double>());
    EXPECT_NEAR(uv.x(), 400.0, 1e-3);
    EXPECT_NEAR(uv.y(), 100.0, 1e-3);
}

TEST(OrganizedCloud, RejectsWrongImage) {
    const PinholeIntrinsics K = PinholeIntrinsics::kinectV1();
    EXPECT_THROW(depthToCloudC(cv::Mat(480, 640, CV_32FC1), K, 0.001), InputError);
    EXPECT_THROW(depthToCloudC(cv::Mat(240, 320, CV_16UC1), K, 0.001), InputError);
}
