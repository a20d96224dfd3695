// sensor_msgs images as our frames' images (internal to capture: the ros and bag sources).
#pragma once

#include <string>

#include <opencv2/core.hpp>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>

#include "rgbd/pinhole.h"

namespace grasp::capture {

/// BGR from bgr8, rgb8 or mono8. Throws InputError naming `where` for another encoding or a short buffer.
cv::Mat colorFromImage(const sensor_msgs::Image& m, const std::string& where);
/// Millimetres from 16UC1 (mm) or 32FC1 (metres; NaN and 0 are no reading).
cv::Mat depthFromImage(const sensor_msgs::Image& m, const std::string& where);
/// BGR from a CompressedImage (jpeg or png, as image_transport's compressed plugin writes it).
cv::Mat colorFromCompressed(const sensor_msgs::CompressedImage& m, const std::string& where);
/// Millimetres from compressed_depth_image_transport's 16UC1 "compressedDepth" (a 12-byte header, then PNG).
cv::Mat depthFromCompressed(const sensor_msgs::CompressedImage& m, const std::string& where);
/// The pinhole model of K, at the info's size.
rgbd::PinholeIntrinsics intrinsicsFrom(const sensor_msgs::CameraInfo& info);
/// Throws InputError naming `where` (the source and frame) and both topics when colour and depth
/// differ in size (depth not registered).
void requireSameSize(const cv::Mat& color, const cv::Mat& depth, const std::string& where,
                     const std::string& color_topic, const std::string& depth_topic);

}  // namespace grasp::capture
