// Two transforms of pixel sets that the per-frame observer runs on every frame: connected blobs and
// the nearest of some seed pixels. Each keeps its buffers from frame to frame, so a frame allocates
// nothing once the first has grown them.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace grasp::perception {

/// 8-connected blobs of the non-zero pixels of a CV_8UC1 image: labels 1..count, numbered in the
/// scan order of each blob's first pixel, 0 for the background. Two passes with union-find.
class BlobLabeller {
public:
    /// Labels `mask` (a view into a larger image is fine). Returns the number of labels including
    /// the background's 0, as cv::connectedComponents does.
    int label(const cv::Mat& mask);
    /// The label of pixel (u, v) of the mask last labelled.
    int at(int u, int v) const { return labels_[static_cast<size_t>(v) * width_ + u]; }

private:
    int find(int label);
    void merge(int a, int b);  ///< two provisional labels of one blob
    std::vector<int> labels_;
    std::vector<int> parent_;  ///< provisional label -> a smaller one of the same blob, or itself
    std::vector<int> final_;   ///< provisional label -> final label
    int width_ = 0;
};

/// For every pixel of a box, the city-block (L1) distance to the nearest seed pixel and a value
/// carried from that seed. Two chamfer passes with the 5x5 mask (1 along the axes, 2 diagonally, 3
/// for a knight's move), which is exact for the L1 distance. Of seeds equally near, the one kept is
/// the one cv::distanceTransform's labels give (its 5x5 pass with labels: the same neighbours in the
/// same order, replaced only when strictly nearer), so the observer's results stay those it had
/// with OpenCV's transform; tests check both against it.
class NearestSeed {
public:
    /// `box` in image coordinates; `seed_pixels` as v * image_width + u, all inside the box;
    /// `value_of` gives each seed's value.
    template <class ValueOf>
    void compute(const cv::Rect& box, int image_width, const std::vector<int>& seed_pixels, ValueOf value_of) {
        reset(box);
        for (int p : seed_pixels) {
            const size_t i = index(p % image_width, p / image_width);
            distance_[i] = 0;
            value_[i] = value_of(p);
        }
        propagate();
    }
    /// Pixel (u, v) in image coordinates, inside the box.
    int distance(int u, int v) const { return distance_[index(u, v)]; }
    std::uint16_t value(int u, int v) const { return static_cast<std::uint16_t>(value_[index(u, v)]); }

private:
    static constexpr int kBorder = 2;  ///< the 5x5 mask's reach: a frame of unreachable pixels
    void reset(const cv::Rect& box);
    void propagate();
    size_t index(int u, int v) const {
        return static_cast<size_t>(v - box_.y + kBorder) * stride_ + (u - box_.x + kBorder);
    }
    cv::Rect box_;
    int stride_ = 0;
    std::vector<std::int32_t> distance_, value_;      // the box with its frame
    std::vector<std::int32_t> row_best_, row_value_;  // one row's offers from the rows before it
};

}  // namespace grasp::perception
