#include "capture/kinect_depth.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>

namespace grasp::capture {

namespace {

constexpr double kReferenceDistanceCm = 120.0, kReferencePixelSizeMm = 0.1042, kEmitterToCmosCm = 7.5;
constexpr double kConstShift = 200.0, kParameterCoefficient = 4.0, kShiftScale = 10.0, kS2dConstOffset = 0.375;

double rawToMmExact(double raw) {
    const double fixed_ref_x = (raw - kParameterCoefficient * kConstShift) / kParameterCoefficient - kS2dConstOffset;
    const double metric = fixed_ref_x * kReferencePixelSizeMm;
    return kShiftScale * (metric * kReferenceDistanceCm / (kEmitterToCmosCm - metric) + kReferenceDistanceCm);
}

// libfreenect's table: truncated to an integer as its uint16_t return does; 0 where out of range.
const std::array<std::uint16_t, 2048>& rawToMmTable() {
    static const std::array<std::uint16_t, 2048> table = [] {
        std::array<std::uint16_t, 2048> t{};
        for (int raw = 0; raw < 2047; ++raw) {
            const double mm = rawToMmExact(raw);
            t[static_cast<size_t>(raw)] = mm > 0 && mm < 10000 ? static_cast<std::uint16_t>(mm) : 0;
        }
        return t;
    }();
    return table;
}

}  // namespace

std::uint16_t kinectRawToMm(std::uint16_t raw) { return raw < 2047 ? rawToMmTable()[raw] : 0; }

std::uint16_t kinectMmToRaw(std::uint16_t mm) {
    if (mm == 0) return kKinectNoReading;
    const auto& table = rawToMmTable();
    // The table rises with raw from 0 up to where the depth leaves the range: search that part.
    static const auto valid_end = std::find(table.begin(), table.begin() + 2047, std::uint16_t{0});
    const auto above = std::lower_bound(table.begin(), valid_end, mm);
    if (above == table.begin()) return mm + 20 < *above ? kKinectNoReading : 0;
    if (above == valid_end)
        return mm - *(above - 1) > 20 ? kKinectNoReading : static_cast<std::uint16_t>(above - 1 - table.begin());
    const bool lower_nearer = mm - *(above - 1) <= *above - mm;
    return static_cast<std::uint16_t>((lower_nearer ? above - 1 : above) - table.begin());
}

}  // namespace grasp::capture
