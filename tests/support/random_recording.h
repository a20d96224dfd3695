// A recording of random colour and depth for tests that need every pixel to matter (importers,
// ROS round trips): any byte lost or changed on the way shows.
#pragma once

#include <filesystem>
#include <random>

#include "rgbd/recording.h"

namespace grasp::test {

// A recording of random colour and depth (a tenth of the pixels without a reading), at 30 fps.
inline std::filesystem::path writeRandomRecording(const std::filesystem::path& dir, int frames, int width = 64,
                                                  int height = 48) {
    rgbd::RecordingInfo info;
    info.intrinsics = {width, height, 57.0, 58.5, width / 2.0 - 0.3, height / 2.0 + 0.4};
    info.source = "test";
    rgbd::RecordingWriter writer(dir, info);
    std::mt19937 rng(7);
    std::uniform_int_distribution<int> byte(0, 255), depth(300, 13000), tenth(0, 9);
    for (int i = 0; i < frames; ++i) {
        rgbd::RgbdFrame f;
        f.index = i;
        f.color = cv::Mat(height, width, CV_8UC3);
        f.depth_mm = cv::Mat(height, width, CV_16UC1);
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < width; ++x) {
                f.color.at<cv::Vec3b>(y, x) = cv::Vec3b(byte(rng), byte(rng), byte(rng));
                f.depth_mm.at<std::uint16_t>(y, x) = tenth(rng) == 0 ? 0 : static_cast<std::uint16_t>(depth(rng));
            }
        writer.writeFrame(f);
    }
    return writer.commit();
}

}  // namespace grasp::test
