// Depth for the part of the hand nearer than the sensor's minimum range, which has no reading
// (virtual-kinect.md). That part is the hand's nearest, the read part its farthest. The hand's depth
// profile, taken from a frame where it was read, is placed along the view so that its farthest share
// matches the read pixels' depths; its nearest share then gives the unread part its depth. Put just
// inside the range instead, an unread part well nearer than the range (a wrist entering the view
// close to the camera) lies centimetres too deep along its rays.
#pragma once

#include <optional>
#include <vector>

namespace grasp::perception {

/// A hand's pixel depths (camera z) less their mean, in ascending order: its shape along the view.
class DepthProfile {
public:
    /// `depths_m` must not be empty.
    explicit DepthProfile(const std::vector<float>& depths_m);
    /// The offset at quantile q (0: nearest, 1: farthest), linear between the samples.
    double at(double q) const;
    size_t size() const { return offsets_.size(); }

private:
    std::vector<double> offsets_;
};

/// The depth for a frame's pixels put nearer than the range: the mean of the profile's nearest
/// `near_range` of `pixels`, with the profile placed so that its farthest share lies on `read_m` (the
/// depths of the frame's pixels with a reading of their own, in any order). None when nothing was
/// read, or when that depth is not nearer than `limit_m` (the observer's just-inside-the-range
/// depth stands then: an unread pixel cannot lie beyond the range).
std::optional<float> nearRangeDepth(const DepthProfile& profile, std::vector<float> read_m, int pixels, int near_range,
                                    float limit_m);

}  // namespace grasp::perception
