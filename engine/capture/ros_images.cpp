#include "capture/ros_images.h"

#include <cmath>
#include <cstdint>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "capture/depth_units.h"
#include "core/errors.h"

namespace grasp::capture {

namespace {

std::string sizeOf(const sensor_msgs::Image& m) { return std::to_string(m.width) + "x" + std::to_string(m.height); }

// The message's pixels without a copy; checks that the buffer holds them.
cv::Mat wrap(const sensor_msgs::Image& m, int type, const std::string& where) {
    const size_t row = size_t(m.width) * CV_ELEM_SIZE(type);
    if (m.step < row || m.data.size() < size_t(m.step) * m.height)
        throw InputError(where + ": an image of " + std::to_string(m.data.size()) + " bytes for " + sizeOf(m) + " " +
                         m.encoding);
    return cv::Mat(static_cast<int>(m.height), static_cast<int>(m.width), type,
                   const_cast<std::uint8_t*>(m.data.data()), m.step);
}

}  // namespace

cv::Mat colorFromImage(const sensor_msgs::Image& m, const std::string& where) {
    cv::Mat bgr;
    if (m.encoding == "bgr8") bgr = wrap(m, CV_8UC3, where).clone();
    else if (m.encoding == "rgb8") cv::cvtColor(wrap(m, CV_8UC3, where), bgr, cv::COLOR_RGB2BGR);
    else if (m.encoding == "mono8") cv::cvtColor(wrap(m, CV_8UC1, where), bgr, cv::COLOR_GRAY2BGR);
    else throw InputError(where + ": encoding '" + m.encoding + "'; colour must be bgr8, rgb8 or mono8");
    return bgr;
}

cv::Mat depthFromImage(const sensor_msgs::Image& m, const std::string& where) {
    if (m.encoding != "16UC1" && m.encoding != "mono16" && m.encoding != "32FC1")
        throw InputError(where + ": encoding '" + m.encoding +
                         "'; depth must be 16UC1 (millimetres) or 32FC1 (metres)");
    if (m.is_bigendian) throw InputError(where + ": big-endian depth, which this build does not read");
    if (m.encoding != "32FC1") return wrap(m, CV_16UC1, where).clone();
    const cv::Mat metres = wrap(m, CV_32FC1, where);
    cv::Mat mm(metres.size(), CV_16UC1);
    for (int y = 0; y < metres.rows; ++y)
        for (int x = 0; x < metres.cols; ++x) mm.at<std::uint16_t>(y, x) = millimetresOf(metres.at<float>(y, x));
    return mm;
}

cv::Mat colorFromCompressed(const sensor_msgs::CompressedImage& m, const std::string& where) {
    if (m.format.find("compressedDepth") != std::string::npos)
        throw InputError(where + ": format '" + m.format + "' is depth, not colour");
    cv::Mat image = cv::imdecode(m.data, cv::IMREAD_COLOR);
    if (image.empty()) throw InputError(where + ": the compressed image (format '" + m.format + "') does not decode");
    return image;
}

cv::Mat depthFromCompressed(const sensor_msgs::CompressedImage& m, const std::string& where) {
    if (m.format.find("compressedDepth") == std::string::npos)
        throw InputError(where + ": format '" + m.format + "' is not compressedDepth");
    if (m.format.rfind("16UC1", 0) != 0)
        throw InputError(where + ": format '" + m.format + "'; this build reads 16UC1 compressedDepth only");
    constexpr size_t kConfigHeaderBytes = 12;  // compressed_depth_image_transport's ConfigHeader
    if (m.data.size() <= kConfigHeaderBytes) throw InputError(where + ": a compressedDepth message without an image");
    const std::vector<std::uint8_t> png(m.data.begin() + kConfigHeaderBytes, m.data.end());
    cv::Mat depth = cv::imdecode(png, cv::IMREAD_UNCHANGED);
    if (depth.empty() || depth.type() != CV_16UC1)
        throw InputError(where + ": the compressedDepth image does not decode as 16-bit depth");
    return depth;
}

rgbd::PinholeIntrinsics intrinsicsFrom(const sensor_msgs::CameraInfo& k) {
    return {static_cast<int>(k.width), static_cast<int>(k.height), k.K[0], k.K[4], k.K[2], k.K[5]};
}

void requireSameSize(const cv::Mat& color, const cv::Mat& depth, const std::string& where,
                     const std::string& color_topic, const std::string& depth_topic) {
    if (color.size() == depth.size()) return;
    throw InputError(where + ": colour on " + color_topic + " is " + std::to_string(color.cols) + "x" +
                     std::to_string(color.rows) + ", depth on " + depth_topic + " " + std::to_string(depth.cols) + "x" +
                     std::to_string(depth.rows) +
                     ": the depth must be registered to the colour image (depth_registered)");
}

}  // namespace grasp::capture
