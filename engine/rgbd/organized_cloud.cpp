#include "rgbd/organized_cloud.h"

#include <limits>
#include <sstream>

#include "core/errors.h"

namespace grasp::rgbd {
namespace {

// Back-projects with an affine map applied per point: identity for C, X_WC for W. Doing both in one
// pass keeps the VGA frame at one sweep over memory.
OrganizedCloud backProject(const cv::Mat& depth, const PinholeIntrinsics& K, double depth_unit_m,
                           const Eigen::Matrix3f& R, const Eigen::Vector3f& t) {
    if (depth.type() != CV_16UC1 || depth.cols != K.width || depth.rows != K.height) {
        std::ostringstream msg;
        msg << "depth image must be " << K.width << "x" << K.height << " 16-bit single-channel, got " << depth.cols
            << "x" << depth.rows << " of type " << depth.type();
        throw InputError(msg.str());
    }
    OrganizedCloud cloud;
    cloud.width = K.width;
    cloud.height = K.height;
    cloud.points.resize(static_cast<size_t>(K.width) * K.height);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float unit = static_cast<float>(depth_unit_m);
    const float inv_fx = static_cast<float>(1.0 / K.fx), inv_fy = static_cast<float>(1.0 / K.fy);
    const float cx = static_cast<float>(K.cx), cy = static_cast<float>(K.cy);
    // Column factors (u - cx) / fx are the same on every row.
    std::vector<float> ray_x(K.width);
    for (int u = 0; u < K.width; ++u) ray_x[u] = (u - cx) * inv_fx;
    for (int v = 0; v < K.height; ++v) {
        const auto* row = depth.ptr<std::uint16_t>(v);
        const float ray_y = (v - cy) * inv_fy;
        Eigen::Vector3f* out = cloud.points.data() + static_cast<size_t>(v) * K.width;
        for (int u = 0; u < K.width; ++u) {
            if (row[u] == 0) {
                out[u] = Eigen::Vector3f(nan, nan, nan);
                continue;
            }
            const float z = row[u] * unit;
            out[u] = R * Eigen::Vector3f(ray_x[u] * z, ray_y * z, z) + t;
        }
    }
    return cloud;
}

}  // namespace

int OrganizedCloud::validCount() const {
    int n = 0;
    for (const auto& p : points) n += isValid(p);
    return n;
}

OrganizedCloud depthToCloudC(const cv::Mat& depth, const PinholeIntrinsics& K, double depth_unit_m) {
    return backProject(depth, K, depth_unit_m, Eigen::Matrix3f::Identity(), Eigen::Vector3f::Zero());
}

OrganizedCloud depthToCloudW(const cv::Mat& depth, const PinholeIntrinsics& K, double depth_unit_m,
                             const Eigen::Isometry3d& X_WC) {
    return backProject(depth, K, depth_unit_m, X_WC.linear().cast<float>(), X_WC.translation().cast<float>());
}

OrganizedCloud transformCloud(const OrganizedCloud& cloud_B, const Eigen::Isometry3d& X_AB) {
    OrganizedCloud out = cloud_B;
    const Eigen::Matrix3f R = X_AB.linear().cast<float>();
    const Eigen::Vector3f t = X_AB.translation().cast<float>();
    for (auto& p : out.points) {
        if (OrganizedCloud::isValid(p)) p = R * p + t;
    }
    return out;
}

}  // namespace grasp::rgbd
