// The Kinect v1 depth error model that perception's thresholds rest on (virtual-kinect.md).
#pragma once

#include <cmath>

namespace grasp::perception {

/// Axial noise, Nguyen, Izadi and Lovell (2012): sigma_z = 0.0012 + 0.0019 (z - 0.4)^2, metres, for a
/// surface facing the camera at depth z (metres).
inline double kinectSigmaZ(double z_m) { return 0.0012 + 0.0019 * (z_m - 0.4) * (z_m - 0.4); }

/// Depth quantisation, Khoshelham and Elberink (2012): one 1/8-pixel disparity step is about
/// 2.85e-3 z^2 metres at depth z (metres).
inline double kinectDepthStep(double z_m) { return 2.85e-3 * z_m * z_m; }

/// The smallest decrease of depth (metres) at a pixel whose reference depth is z_m that counts as
/// "something is now in front": k_sigma standard deviations of the difference of two noisy readings
/// (sqrt(2) sigma_z) plus two quantisation steps, plus a fixed margin (metres).
inline double depthChangeThreshold(double z_m, double k_sigma = 3.0, double margin_m = 0.002) {
    return k_sigma * std::sqrt(2.0) * kinectSigmaZ(z_m) + 2.0 * kinectDepthStep(z_m) + margin_m;
}

}  // namespace grasp::perception
