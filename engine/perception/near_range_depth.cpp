#include "perception/near_range_depth.h"

#include <algorithm>
#include <cassert>
#include <functional>

namespace grasp::perception {

DepthProfile::DepthProfile(const std::vector<float>& depths_m) {
    assert(!depths_m.empty());
    double mean = 0.0;
    for (float z : depths_m) mean += z;
    mean /= static_cast<double>(depths_m.size());
    offsets_.reserve(depths_m.size());
    for (float z : depths_m) offsets_.push_back(z - mean);
    std::sort(offsets_.begin(), offsets_.end());
}

double DepthProfile::at(double q) const {
    const double x = std::clamp(q, 0.0, 1.0) * static_cast<double>(offsets_.size() - 1);
    const size_t i = std::min(static_cast<size_t>(x), offsets_.size() - 1);
    const size_t j = std::min(i + 1, offsets_.size() - 1);
    return offsets_[i] + (x - static_cast<double>(i)) * (offsets_[j] - offsets_[i]);
}

std::optional<float> nearRangeDepth(const DepthProfile& profile, std::vector<float> read_m, int pixels, int near_range,
                                    float limit_m) {
    if (read_m.empty() || pixels <= 0 || near_range <= 0) return std::nullopt;
    // The k-th farthest read pixel sits at the profile's quantile 1 - (k + 1/2) / pixels: the
    // hand's mean depth is where the two agree on average.
    std::sort(read_m.begin(), read_m.end(), std::greater<float>());
    const double n = pixels;
    double centre = 0.0;
    for (size_t k = 0; k < read_m.size(); ++k) centre += read_m[k] - profile.at(1.0 - (k + 0.5) / n);
    centre /= static_cast<double>(read_m.size());
    // The unread pixels are the nearest: the profile's first near_range of them.
    double near = 0.0;
    for (int k = 0; k < near_range; ++k) near += profile.at((k + 0.5) / n);
    const double depth = centre + near / near_range;
    if (!(depth < limit_m)) return std::nullopt;
    return static_cast<float>(depth);
}

}  // namespace grasp::perception
