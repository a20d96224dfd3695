// The hand ROI: its scale follows the hand's metric size, not its distance; it keeps the hand
// component; it leaves a zero margin.
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/errors.h"
#include "handpose/hand_roi.h"

using namespace grasp;
using namespace grasp::handpose;

namespace {

// The mask of a disc of radius r_m metres facing a camera at the origin (X_WC = identity), at depth z.
cv::Mat discMask(const rgbd::PinholeIntrinsics& K, const Eigen::Vector3d& c, double r_m) {
    cv::Mat mask(K.height, K.width, CV_8UC1, cv::Scalar(0));
    const Eigen::Vector2d uv = K.project(c);
    cv::circle(mask, cv::Point(int(std::lround(uv.x())), int(std::lround(uv.y()))),
               int(std::lround(K.fx * r_m / c.z())), cv::Scalar(255), cv::FILLED);
    return mask;
}

}  // namespace

TEST(HandRoi, ScaleDoesNotDependOnDistance) {
    const rgbd::PinholeIntrinsics K = rgbd::PinholeIntrinsics::kinectV1();
    const Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
    const Eigen::Vector3d near(0.05, -0.02, 0.6), far(0.05 * 1.8, -0.02 * 1.8, 1.08);
    const auto a = extractHandRoi(discMask(K, near, 0.05), near, K, X_WC);
    const auto b = extractHandRoi(discMask(K, far, 0.05), far, K, X_WC);
    ASSERT_TRUE(a && b);
    // The ROI in pixels shrinks with distance; the normalised hand does not.
    EXPECT_NEAR(double(a->rect.width) / b->rect.width, 1.8, 0.05);
    cv::Mat both, either;
    cv::bitwise_and(a->binary, b->binary, both);
    cv::bitwise_or(a->binary, b->binary, either);
    EXPECT_GT(double(cv::countNonZero(both)) / cv::countNonZero(either), 0.9) << "intersection over union";
    // A 5 cm disc in a 26 cm ROI of 56 inner pixels has a radius of about 10.8 px.
    const double area = cv::countNonZero(a->binary);
    EXPECT_NEAR(std::sqrt(area / M_PI), 56.0 * 0.05 / 0.26, 1.0);
}

TEST(HandRoi, KeepsTheHandAndLeavesAZeroMargin) {
    const rgbd::PinholeIntrinsics K = rgbd::PinholeIntrinsics::kinectV1();
    const Eigen::Vector3d hand(0.0, 0.0, 0.7);
    cv::Mat mask = discMask(K, hand, 0.04);
    cv::circle(mask, cv::Point(319 + 70, 239 - 60), 6, cv::Scalar(255), cv::FILLED);  // a stray blob in the ROI
    const auto roi = extractHandRoi(mask, hand, K, Eigen::Isometry3d::Identity());
    ASSERT_TRUE(roi);
    cv::Mat labels;
    EXPECT_EQ(cv::connectedComponents(roi->binary, labels), 2) << "background and the hand only";
    const RoiOptions o;
    const cv::Rect inner(o.margin_px, o.margin_px, o.size_px - 2 * o.margin_px, o.size_px - 2 * o.margin_px);
    EXPECT_EQ(cv::countNonZero(roi->binary), cv::countNonZero(roi->binary(inner)));
    // Nothing to see: no ROI. Behind the camera: no ROI. A wrong mask: an error.
    EXPECT_FALSE(
        extractHandRoi(cv::Mat(K.height, K.width, CV_8UC1, cv::Scalar(0)), hand, K, Eigen::Isometry3d::Identity()));
    EXPECT_FALSE(extractHandRoi(mask, Eigen::Vector3d(0, 0, -1), K, Eigen::Isometry3d::Identity()));
    EXPECT_THROW(extractHandRoi(cv::Mat(10, 10, CV_8UC1), hand, K, Eigen::Isometry3d::Identity()), InputError);
}
