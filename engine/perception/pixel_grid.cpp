#include "perception/pixel_grid.h"

#include <algorithm>

#include "core/errors.h"

namespace grasp::perception {

int BlobLabeller::find(int label) {
    while (parent_[label] != label) {
        parent_[label] = parent_[parent_[label]];  // path halving
        label = parent_[label];
    }
    return label;
}

void BlobLabeller::merge(int a, int b) {
    const int ra = find(a), rb = find(b);
    if (ra != rb) parent_[std::max(ra, rb)] = std::min(ra, rb);
}

int BlobLabeller::label(const cv::Mat& mask) {
    if (mask.type() != CV_8UC1) throw InputError("blob labelling: the mask must be 8-bit, one channel");
    width_ = mask.cols;
    labels_.assign(static_cast<size_t>(mask.rows) * mask.cols, 0);
    parent_.assign(1, 0);
    // First pass: a provisional label per pixel from its four neighbours seen before it (left, and
    // the three above), the smaller root kept where two blobs meet. Neighbours that touch each other
    // are one blob already: with the left one set, only the upper right can bring another.
    for (int v = 0; v < mask.rows; ++v) {
        const std::uint8_t* row = mask.ptr<std::uint8_t>(v);
        int* out = &labels_[static_cast<size_t>(v) * width_];
        const int* above = v > 0 ? out - width_ : nullptr;
        for (int u = 0; u < width_; ++u) {
            if (!row[u]) continue;
            const int left = u > 0 ? out[u - 1] : 0;
            const int up = above ? above[u] : 0;
            const int up_left = above && u > 0 ? above[u - 1] : 0;
            const int up_right = above && u + 1 < width_ ? above[u + 1] : 0;
            int label = left ? left : up ? up : up_left ? up_left : up_right;
            if (!label) {
                label = static_cast<int>(parent_.size());
                parent_.push_back(label);
            } else if (up_right && !up && (left || up_left)) {
                merge(label, up_right);
            }
            out[u] = label;
        }
    }
    // Final labels in the order the roots were created, that is, of each blob's first pixel.
    int count = 0;
    final_.assign(parent_.size(), 0);
    for (size_t l = 1; l < parent_.size(); ++l) {
        const int root = find(static_cast<int>(l));  // never larger than l: its final label is known
        final_[l] = root == static_cast<int>(l) ? ++count : final_[root];
    }
    for (int& l : labels_) l = final_[l];
    return count + 1;
}

namespace {
constexpr std::int32_t kUnreached = 1 << 30;  // far beyond any distance in an image, and + 3 cannot overflow
}

void NearestSeed::reset(const cv::Rect& box) {
    box_ = box;
    stride_ = box.width + 2 * kBorder;
    const size_t n = static_cast<size_t>(stride_) * (box.height + 2 * kBorder);
    distance_.assign(n, kUnreached);
    value_.assign(n, 0);
}

namespace {

// The offer (distance, value) replaces the best so far only where strictly nearer: of seeds equally
// near, the first offered stays. Without branches, so that the loops over a row vectorise.
inline void takeNearer(std::int32_t& best, std::int32_t& best_value, std::int32_t distance, std::int32_t value) {
    const bool nearer = distance < best;
    best = nearer ? distance : best;
    best_value = nearer ? value : best_value;
}

// For each pixel of a row, the nearest of the seven offers of the mask's rows at `side` (-1: the
// two rows above, in the forward pass's order; +1: the two below, in the backward pass's order).
// They come from rows already final in this pass, so the loop has no dependence from pixel to pixel.
void offersFromOtherRows(const std::int32_t* __restrict distance, const std::int32_t* __restrict value,
                         std::ptrdiff_t stride, int width, int side, std::int32_t* __restrict best_out,
                         std::int32_t* __restrict value_out) {
    const std::ptrdiff_t s = side * stride, far = 2 * side * stride;
    for (int u = 0; u < width; ++u) {
        // Forward (side -1): up two rows at u - 1 and u + 1, then the row above from u - 2 to u + 2.
        // Backward (side +1): the mirror image, u + 1 and u - 1 two rows down, then u + 2 to u - 2.
        const std::ptrdiff_t i = u, o = side;  // o: the step towards the pixels the pass visited first
        std::int32_t best = distance[i + far + o] + 3, best_value = value[i + far + o];
        takeNearer(best, best_value, distance[i + far - o] + 3, value[i + far - o]);
        takeNearer(best, best_value, distance[i + s + 2 * o] + 3, value[i + s + 2 * o]);
        takeNearer(best, best_value, distance[i + s + o] + 2, value[i + s + o]);
        takeNearer(best, best_value, distance[i + s] + 1, value[i + s]);
        takeNearer(best, best_value, distance[i + s - o] + 2, value[i + s - o]);
        takeNearer(best, best_value, distance[i + s - 2 * o] + 3, value[i + s - 2 * o]);
        best_out[u] = best, value_out[u] = best_value;
    }
}

}  // namespace

void NearestSeed::propagate() {
    row_best_.resize(box_.width);
    row_value_.resize(box_.width);
    // Forward: the mask's half seen before a pixel in scan order, the rows above first, then the
    // left neighbour; seeds stay.
    for (int v = 0; v < box_.height; ++v) {
        const size_t row = static_cast<size_t>(v + kBorder) * stride_ + kBorder;
        std::int32_t* distance = distance_.data() + row;
        std::int32_t* value = value_.data() + row;
        offersFromOtherRows(distance, value, stride_, box_.width, -1, row_best_.data(), row_value_.data());
        for (int u = 0; u < box_.width; ++u) {
            if (distance[u] == 0) continue;
            std::int32_t best = kUnreached, best_value = 0;
            takeNearer(best, best_value, row_best_[u], row_value_[u]);
            takeNearer(best, best_value, distance[u - 1] + 1, value[u - 1]);
            distance[u] = best, value[u] = best_value;
        }
    }
    // Backward: the other half, mirrored, from the last pixel back; pixels at most 1 away cannot
    // get nearer.
    for (int v = box_.height - 1; v >= 0; --v) {
        const size_t row = static_cast<size_t>(v + kBorder) * stride_ + kBorder;
        std::int32_t* distance = distance_.data() + row;
        std::int32_t* value = value_.data() + row;
        offersFromOtherRows(distance, value, stride_, box_.width, +1, row_best_.data(), row_value_.data());
        for (int u = box_.width - 1; u >= 0; --u) {
            if (distance[u] <= 1) continue;
            std::int32_t best = distance[u], best_value = value[u];
            takeNearer(best, best_value, row_best_[u], row_value_[u]);
            takeNearer(best, best_value, distance[u + 1] + 1, value[u + 1]);
            distance[u] = best, value[u] = best_value;
        }
    }
}

}  // namespace grasp::perception
