// The region of interest around the hand (paper III.C): centred on the projection of the hand's 3D
// centroid, sized by projecting a point a fixed metric distance away, so the hand's scale in the ROI
// does not depend on its distance from the sensor. The skin mask inside it becomes a binary N x N
// image with a zero margin, ready for HLAC.
#pragma once

#include <optional>
#include <string>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "rgbd/pinhole.h"

namespace grasp::handpose {

/// Frames before the end of the approach stage whose hand image is recognised: the pre-grasp pose
/// is fully formed there and the fingers have not begun to close. Seeding and observing use the same.
inline constexpr int kRoiFramesBeforeApproachEnd = 3;

struct RoiOptions {
    double half_size_m = 0.13;  ///< half the ROI's side, metres at the hand's depth
    int size_px = 64;           ///< N of the normalised image
    int margin_px = 4;          ///< zero border so "valid" and zero-padded HLAC agree up to r = 4
    int min_hand_pixels = 80;   ///< fewer skin pixels in the ROI than this: no hand image
};

struct HandRoi {
    cv::Rect rect;        ///< in the colour image, pixels (may extend beyond the image)
    cv::Mat binary;       ///< CV_8UC1 size_px x size_px, 255 = hand
    int hand_pixels = 0;  ///< skin pixels of the kept component, in the original ROI
};

/// Cuts the hand out of `skin_mask` (CV_8UC1, non-zero = skin) around the hand centroid p_WH seen by
/// a camera with intrinsics K at X_WC. Keeps the skin component nearest the centre. Returns nothing
/// when the centroid is behind the camera or too little skin is in the ROI. Throws InputError when
/// the mask does not match the intrinsics.
std::optional<HandRoi> extractHandRoi(const cv::Mat& skin_mask, const Eigen::Vector3d& p_WH,
                                      const rgbd::PinholeIntrinsics& K, const Eigen::Isometry3d& X_WC,
                                      const RoiOptions& options = {});

}  // namespace grasp::handpose
