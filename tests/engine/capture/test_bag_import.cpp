// ROS bag import against the recording it came from: a bag written here with rosbag's own writer
// (raw Image colour and depth, or jpeg-free CompressedImage png colour and compressedDepth) imports back
// pixel for pixel with the CameraInfo's intrinsics; bad bags get one line naming the file and what
// is wrong, and nothing is written.
#include <filesystem>
#include <fstream>
#include <functional>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <rosbag/bag.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>

#include "capture/frame_source.h"
#include "capture/record.h"
#include "core/errors.h"
#include "support/random_recording.h"
#include "support/same_frames.h"
#include "support/temp_dir.h"

namespace fs = std::filesystem;
using namespace grasp;

namespace {

sensor_msgs::Image imageMessage(const cv::Mat& m, const std::string& encoding, const ros::Time& stamp) {
    sensor_msgs::Image msg;
    msg.header.stamp = stamp;
    msg.width = static_cast<std::uint32_t>(m.cols);
    msg.height = static_cast<std::uint32_t>(m.rows);
    msg.encoding = encoding;
    msg.step = static_cast<std::uint32_t>(m.cols * m.elemSize());
    const cv::Mat continuous = m.isContinuous() ? m : m.clone();
    msg.data.assign(continuous.data, continuous.data + continuous.total() * continuous.elemSize());
    return msg;
}

struct BagStyle {
    bool compressed = false;
    bool with_depth = true;
    std::string color_encoding = "rgb8";
    int odd_depth_frame = -1;  ///< this frame's depth half the size
};

// The recording as a bag of the openni_launch topics (or their compressed forms), one stamp per frame.
void writeBag(const rgbd::RecordingReader& rec, const fs::path& file, const BagStyle& style) {
    rosbag::Bag bag;
    bag.open(file.string(), rosbag::bagmode::Write);
    const rgbd::PinholeIntrinsics& k = rec.info().intrinsics;
    for (int i = 0; i < rec.frameCount(); ++i) {
        const rgbd::RgbdFrame f = rec.readFrame(i);
        const ros::Time stamp(1700000000.0 + i / rec.info().fps);
        sensor_msgs::CameraInfo info;
        info.header.stamp = stamp;
        info.width = static_cast<std::uint32_t>(k.width);
        info.height = static_cast<std::uint32_t>(k.height);
        info.K = {k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1};
        bag.write("/camera/rgb/camera_info", stamp, info);
        cv::Mat depth = f.depth_mm;
        if (i == style.odd_depth_frame) cv::resize(depth, depth, cv::Size(), 0.5, 0.5, cv::INTER_NEAREST);
        if (style.compressed) {
            sensor_msgs::CompressedImage color;
            color.header.stamp = stamp;
            color.format = "bgr8; png compressed bgr8";
            cv::imencode(".png", f.color, color.data);
            bag.write("/camera/rgb/image_rect_color/compressed", stamp, color);
            sensor_msgs::CompressedImage d;
            d.header.stamp = stamp;
            d.format = "16UC1; compressedDepth png";
            std::vector<std::uint8_t> png;
            cv::imencode(".png", depth, png);
            d.data.assign(12, 0);  // compressed_depth_image_transport's ConfigHeader
            d.data.insert(d.data.end(), png.begin(), png.end());
            if (style.with_depth) bag.write("/camera/depth_registered/image_raw/compressedDepth", stamp, d);
        } else {
            cv::Mat rgb;
            cv::cvtColor(f.color, rgb, cv::COLOR_BGR2RGB);
            bag.write("/camera/rgb/image_rect_color", stamp, imageMessage(rgb, style.color_encoding, stamp));
            if (style.with_depth)
                bag.write("/camera/depth_registered/image_raw", stamp, imageMessage(depth, "16UC1", stamp));
        }
    }
    bag.close();
}

capture::RecordReport importBag(const fs::path& bag, const fs::path& out) {
    const auto source = capture::openFrameSource(bag.string(), {}, false);
    return capture::recordFromSource(*source, out, {});
}

std::string importError(const fs::path& bag, const fs::path& out) {
    try {
        importBag(bag, out);
    } catch (const InputError& e) {
        return e.what();
    }
    return "(no InputError)";
}


}  // namespace

TEST(BagImport, RawImagesImportBitForBitWithTheCameraInfosIntrinsics) {
    test::TempDir tmp;
    const rgbd::RecordingReader original(test::writeRandomRecording(tmp / "original", 8, 96, 72));
    writeBag(original, tmp / "demo.bag", {});
    const capture::RecordReport report = importBag(tmp / "demo.bag", tmp / "imported");
    EXPECT_EQ(report.frames, 8);
    EXPECT_EQ(report.stats.unpaired, 0);
    const rgbd::RecordingReader imported(tmp / "imported");
    test::expectSameFrames(original, imported);
    const rgbd::PinholeIntrinsics &k = imported.info().intrinsics, &truth = original.info().intrinsics;
    EXPECT_EQ(k.width, 96);
    EXPECT_DOUBLE_EQ(k.fx, truth.fx);
    EXPECT_DOUBLE_EQ(k.cy, truth.cy);
    EXPECT_NEAR(imported.info().fps, 30.0, 1e-3);
    EXPECT_FALSE(imported.info().camera_pose_known);
}

TEST(BagImport, CompressedColourAndCompressedDepthImportBitForBit) {
    test::TempDir tmp;
    const rgbd::RecordingReader original(test::writeRandomRecording(tmp / "original", 5, 96, 72));
    writeBag(original, tmp / "compressed.bag", {true});
    const capture::RecordReport report = importBag(tmp / "compressed.bag", tmp / "imported");
    EXPECT_EQ(report.frames, 5);
    test::expectSameFrames(original, rgbd::RecordingReader(tmp / "imported"));
}

TEST(BagImport, BadBagsGetOneLineAndLeaveNothing) {
    test::TempDir tmp;
    const rgbd::RecordingReader original(test::writeRandomRecording(tmp / "original", 4, 96, 72));
    auto check = [&](const std::string& name, const BagStyle& style, const std::string& expected) {
        writeBag(original, tmp / (name + ".bag"), style);
        const std::string error = importError(tmp / (name + ".bag"), tmp / name);
        EXPECT_NE(error.find(expected), std::string::npos) << name << ": " << error;
        EXPECT_NE(error.find(name + ".bag"), std::string::npos) << name << ": the file is not named in " << error;
        EXPECT_FALSE(fs::exists(tmp / name)) << name << ": something was written";
    };
    BagStyle no_depth;
    no_depth.with_depth = false;
    check("no_depth", no_depth,
          "no depth image topic (its topics: /camera/rgb/camera_info [sensor_msgs/CameraInfo], "
          "/camera/rgb/image_rect_color [sensor_msgs/Image])");
    BagStyle yuv;
    yuv.color_encoding = "yuv422";
    check("yuv", yuv, "encoding 'yuv422'; colour must be bgr8, rgb8 or mono8");
    BagStyle odd;
    odd.odd_depth_frame = 2;
    check("odd", odd, "depth on /camera/depth_registered/image_raw 48x36");

    // A bag cut short: the copy holds its first 40 % of bytes.
    writeBag(original, tmp / "whole.bag", {});
    std::ifstream in(tmp / "whole.bag", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(tmp / "truncated.bag", std::ios::binary) << bytes.substr(0, bytes.size() * 2 / 5);
    const std::string truncated = importError(tmp / "truncated.bag", tmp / "truncated");
    EXPECT_NE(truncated.find("truncated.bag: not a readable ROS bag"), std::string::npos) << truncated;
    EXPECT_FALSE(fs::exists(tmp / "truncated"));
}
