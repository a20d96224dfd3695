// Depth in metres (a point's z, a 32FC1 image) as our frames hold it: 16-bit millimetres, 0 for no
// reading (NaN, zero, behind the camera, or beyond what 16 bits of millimetres hold).
#pragma once

#include <cmath>
#include <cstdint>

namespace grasp::capture {

inline std::uint16_t millimetresOf(float z_m) {
    if (!std::isfinite(z_m) || z_m <= 0 || z_m >= 65.535f) return 0;
    return static_cast<std::uint16_t>(std::lround(z_m * 1000.0f));
}

}  // namespace grasp::capture
