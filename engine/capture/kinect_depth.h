// The Kinect v1's raw 11-bit disparity and depth in millimetres, by libfreenect's own formula
// (src/registration.c: freenect_raw_to_mm) with its default zero-plane parameters (reference
// distance 120 cm, reference pixel size 0.1042 mm, emitter to depth-CMOS 7.5 cm, constant shift 200).
// libfreenect converts on the device's own parameters when it registers depth; fakenect plays back
// only raw 11-bit frames, so they are converted here.
#pragma once

#include <cstdint>

namespace grasp::capture {

inline constexpr std::uint16_t kKinectNoReading = 2047;  ///< the raw value without a reading

/// Millimetres for a raw 11-bit value; 0 (no reading) for 2047 and for values outside the sensor's range.
std::uint16_t kinectRawToMm(std::uint16_t raw);

/// The raw value whose millimetres are nearest `mm`; 2047 for 0 (no reading) or a depth out of range.
std::uint16_t kinectMmToRaw(std::uint16_t mm);

}  // namespace grasp::capture
