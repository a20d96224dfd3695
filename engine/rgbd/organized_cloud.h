// Depth images to organised point clouds (one point per pixel, NaN where there is no reading).
#pragma once

#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "rgbd/pinhole.h"

namespace grasp::rgbd {

/// An organised cloud: points[v * width + u] belongs to pixel (u, v). Missing readings are NaN.
/// The frame the points are in is the caller's to name (cloud_C, cloud_W).
struct OrganizedCloud {
    int width = 0;
    int height = 0;
    std::vector<Eigen::Vector3f> points;  ///< metres

    const Eigen::Vector3f& at(int u, int v) const { return points[static_cast<size_t>(v) * width + u]; }
    static bool isValid(const Eigen::Vector3f& p) { return std::isfinite(p.z()); }
    int validCount() const;
};

/// Back-projects a 16-bit depth image (units of `depth_unit_m`, 0 = no reading) into C.
/// Throws InputError when the image is not CV_16UC1 of the intrinsics' size.
OrganizedCloud depthToCloudC(const cv::Mat& depth, const PinholeIntrinsics& K, double depth_unit_m);

/// Back-projects straight into W: p_WP = X_WC * p_CP.
OrganizedCloud depthToCloudW(const cv::Mat& depth, const PinholeIntrinsics& K, double depth_unit_m,
                             const Eigen::Isometry3d& X_WC);

/// Applies X_AB to a cloud in B, giving it in A; NaN points stay NaN.
OrganizedCloud transformCloud(const OrganizedCloud& cloud_B, const Eigen::Isometry3d& X_AB);

}  // namespace grasp::rgbd
