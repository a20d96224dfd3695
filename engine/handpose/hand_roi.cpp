#include "handpose/hand_roi.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "core/errors.h"

namespace grasp::handpose {

std::optional<HandRoi> extractHandRoi(const cv::Mat& skin_mask, const Eigen::Vector3d& p_WH,
                                      const rgbd::PinholeIntrinsics& K, const Eigen::Isometry3d& X_WC,
                                      const RoiOptions& o) {
    if (skin_mask.type() != CV_8UC1 || skin_mask.cols != K.width || skin_mask.rows != K.height)
        throw InputError("skin mask must be " + std::to_string(K.width) + "x" + std::to_string(K.height) + " 8-bit");
    const Eigen::Vector3d p_C = X_WC.inverse() * p_WH;
    if (p_C.z() <= 0.05) return std::nullopt;
    const Eigen::Vector2d center = K.project(p_C);
    // A second point half_size_m to the side, at the same depth, sets the ROI's size in pixels.
    const Eigen::Vector2d side = K.project(p_C + Eigen::Vector3d(o.half_size_m, 0, 0));
    const int half = std::max(4, static_cast<int>(std::lround(side.x() - center.x())));
    HandRoi roi;
    roi.rect = cv::Rect(static_cast<int>(std::lround(center.x())) - half,
                        static_cast<int>(std::lround(center.y())) - half, 2 * half, 2 * half);
    // Copy the ROI, with zeros where it leaves the image.
    cv::Mat crop(roi.rect.size(), CV_8UC1, cv::Scalar(0));
    const cv::Rect inside = roi.rect & cv::Rect(0, 0, K.width, K.height);
    if (inside.area() == 0) return std::nullopt;
    skin_mask(inside).copyTo(crop(inside - roi.rect.tl()));
    cv::threshold(crop, crop, 0, 255, cv::THRESH_BINARY);

    // Keep the component nearest the centre (the hand), not stray skin-coloured blobs.
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(crop, labels, stats, centroids, 8);
    int best = -1;
    double best_score = 1e18;
    for (int i = 1; i < n; ++i) {
        const int area = stats.at<int>(i, cv::CC_STAT_AREA);
        if (area < o.min_hand_pixels / 4) continue;
        const double dx = centroids.at<double>(i, 0) - half, dy = centroids.at<double>(i, 1) - half;
        const double score = std::hypot(dx, dy) / std::sqrt(double(area));  // near and large wins
        if (score < best_score) {
            best_score = score;
            best = i;
        }
    }
    if (best < 0) return std::nullopt;
    roi.hand_pixels = stats.at<int>(best, cv::CC_STAT_AREA);
    if (roi.hand_pixels < o.min_hand_pixels) return std::nullopt;
    const cv::Mat hand = labels == best;

    // Normalise to N x N with a zero margin.
    const int inner = o.size_px - 2 * o.margin_px;
    cv::Mat scaled;
    cv::resize(hand, scaled, cv::Size(inner, inner), 0, 0, cv::INTER_AREA);
    cv::threshold(scaled, scaled, 127, 255, cv::THRESH_BINARY);
    roi.binary = cv::Mat(o.size_px, o.size_px, CV_8UC1, cv::Scalar(0));
    scaled.copyTo(roi.binary(cv::Rect(o.margin_px, o.margin_px, inner, inner)));
    return roi;
}

}  // namespace grasp::handpose
