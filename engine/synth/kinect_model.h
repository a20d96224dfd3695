// The virtual Kinect v1: where it sits on HIRO's head, and its depth and colour noise from the
// published models of virtual-kinect.md.
#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "rgbd/pinhole.h"
#include "synth/noise_rng.h"

namespace grasp::synth {

/// The Kinect on HIRO's head. HEAD_JOINT0 (yaw, z) sits 0.5695 m above CHEST_JOINT0 (hiro.md), and
/// HEAD_JOINT1 (pitch, y; positive looks down) at the same point. Where the Kinect is fixed on the
/// head is not in the robot's model: `mount_in_head` is ours, a named setting.
struct HeadCamera {
    double head_yaw_rad = 0.0;                       ///< HEAD_JOINT0, limit +-1.22173
    double head_pitch_rad = 1.20;                    ///< HEAD_JOINT1 (68.8 deg down), limit -0.349066 .. 1.22173
    Eigen::Vector3d mount_in_head{0.08, 0.0, 0.16};  ///< optical centre in HEAD_JOINT1_Link, metres

    /// X_WC of the optical frame (x right, y down, z along the link's x). Throws InputError when a
    /// head joint is outside its limits.
    Eigen::Isometry3d X_WC() const;
};

struct KinectNoiseOptions {
    bool depth_noise = true;
    bool color_noise = true;
    double baseline_m = 0.075;  ///< IR projector to IR camera, for the shadow band
    double min_range_m = 0.5;   ///< nearer readings are missing
    double max_range_m = 4.0;
    double grazing_limit_deg = 78.0;  ///< surfaces turned further from the ray give no reading
    double lateral_sigma_px = 0.8;    ///< Nguyen et al. 2012
    double color_sigma = 2.0;         ///< 8-bit levels
};

/// Axial noise, Nguyen, Izadi and Lovell 2012: sigma_z = 0.0012 + 0.0019 (z - 0.4)^2
/// + 0.0001 / sqrt(z) * theta^2 / (pi/2 - theta)^2 metres, z in metres, theta the angle between the
/// surface normal and the ray.
double axialSigmaM(double z_m, double theta_rad);

/// Depth step of the 1/8-pixel disparity quantisation, Khoshelham and Elberink 2012: 2.85e-3 z^2.
double disparityStepM(double z_m);

/// |cos| of the angle between the ray to p (in C) and the surface normal that p's four neighbours
/// give by central differences.
inline double surfaceCosToRay(const Eigen::Vector3f& p, const Eigen::Vector3f& left, const Eigen::Vector3f& right,
                              const Eigen::Vector3f& up, const Eigen::Vector3f& down) {
    const Eigen::Vector3f n = (right - left).cross(down - up);
    return std::abs(n.dot(p)) / std::max(1e-12f, n.norm() * p.norm());
}

/// Where a Kinect reads an ideal depth image (CV_32FC1, metres, 0 = nothing), before its noise:
/// CV_8UC1, 1 = read. With depth noise on, a pixel is read where it is in range, has surface at its
/// four neighbours without a depth step (a mixed pixel), lies outside the projector's shadow and
/// faces the ray within the grazing limit; with depth noise off, wherever it is in range. kinectDepth
/// reads exactly these pixels (less the few its noise pushes out of range).
cv::Mat kinectReadable(const cv::Mat& depth_m, const rgbd::PinholeIntrinsics& K, const KinectNoiseOptions& options);

/// Turns an ideal metric depth image (CV_32FC1, metres, 0 = nothing) into a Kinect reading in
/// millimetres (CV_16UC1, 0 = no reading): range limits, the shadow band beside occluding edges,
/// grazing-angle dropout, lateral and axial noise, disparity quantisation. With depth noise off,
/// only the range limits apply and the depth is rounded to millimetres.
cv::Mat kinectDepth(const cv::Mat& depth_m, const rgbd::PinholeIntrinsics& K, const KinectNoiseOptions& options,
                    NoiseRng& rng);

/// Mild sensor noise and a lighting gain on an 8-bit BGR image, in place.
void kinectColor(cv::Mat& bgr, double lighting_gain, const KinectNoiseOptions& options, NoiseRng& rng);

}  // namespace grasp::synth
