// Point clouds in PCL's PCD format (the real clouds in ../shared/data/pcl), read into our own types
// so that PCL stays out of the headers.
#pragma once

#include <filesystem>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace grasp::perception {

/// A cloud as stored: width x height points (height 1 when unorganised), NaN where no reading,
/// in the file's frame (PCL's clouds: the camera's optical frame C, metres).
struct PcdCloud {
    int width = 0;
    int height = 0;
    std::vector<Eigen::Vector3f> points;
    std::vector<cv::Vec3b> bgr;  ///< colour per point (black when the file has none)
    bool has_color = false;
    bool organized() const { return height > 1; }
};

/// Reads x, y, z and, where present, rgb/rgba. Throws InputError naming the file when it is
/// missing, unreadable or has no x, y, z fields.
PcdCloud readPcd(const std::filesystem::path& path);

/// Writes a label per point (same order and width x height as `cloud`) as a binary PCD with fields
/// x y z label. Throws InputError naming the file when it cannot be written.
void writeLabelPcd(const std::filesystem::path& path, const PcdCloud& cloud, const std::vector<int>& labels);

}  // namespace grasp::perception
