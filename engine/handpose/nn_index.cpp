#include "handpose/nn_index.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <numeric>

#include "core/errors.h"

namespace grasp::handpose {
namespace {

constexpr int kChunk = 8;  // dimensions accumulated between two early-termination checks

// The k best hits so far, kept sorted by (distance^2, id).
class TopK {
public:
    explicit TopK(int k) : k_(static_cast<std::size_t>(std::max(k, 1))) { best_.reserve(k_ + 1); }

    // Squared distance a row must not exceed to be able to enter (ties enter when the id is smaller).
    double bound() const { return best_.size() < k_ ? std::numeric_limits<double>::infinity() : best_.back().first; }

    void offer(double d2, std::int64_t id) {
        if (best_.size() == k_ && (d2 > best_.back().first || (d2 == best_.back().first && id > best_.back().second)))
            return;
        const std::pair<double, std::int64_t> item{d2, id};
        best_.insert(std::upper_bound(best_.begin(), best_.end(), item), item);
        if (best_.size() > k_) best_.pop_back();
    }

    std::vector<NnIndex::Hit> hits() const {
        std::vector<NnIndex::Hit> out;
        out.reserve(best_.size());
        for (const auto& [d2, id] : best_) out.push_back({id, std::sqrt(d2)});
        return out;
    }

private:
    std::size_t k_;
    std::vector<std::pair<double, std::int64_t>> best_;
};

// Squared distance, or a value > bound as soon as the partial sum passes it.
inline double partialDistance2(const float* a, const float* b, int dims, double bound) {
    double sum = 0.0;
    int i = 0;
    for (; i + kChunk <= dims; i += kChunk) {
        float s = 0.0f;  // 8 terms in float, then widened: exact enough and vectorisable
        for (int j = 0; j < kChunk; ++j) {
            const float d = a[i + j] - b[i + j];
            s += d * d;
        }
        sum += static_cast<double>(s);
        if (sum > bound) return sum;
    }
    for (; i < dims; ++i) {
        const double d = static_cast<double>(a[i]) - static_cast<double>(b[i]);
        sum += d * d;
    }
    return sum;
}

}  // namespace

void NnIndex::reserve(std::size_t rows) {
    data_.reserve(rows * static_cast<std::size_t>(dims_));
    ids_.reserve(rows);
    groups_.reserve(rows);
}

void NnIndex::add(std::int64_t id, const float* vector, int group) {
    data_.insert(data_.end(), vector, vector + dims_);
    ids_.push_back(id);
    groups_.push_back(group);
    built_ = false;
}

void NnIndex::build() {
    built_ = false;
    ensureBuilt();
}

void NnIndex::ensureBuilt() const {
    if (built_) return;
    const std::size_t n = ids_.size();
    const auto d = static_cast<std::size_t>(dims_);
    direction_.assign(d, 0.0);
    if (d > 0) direction_[0] = 1.0;

    if (n >= 2 && d >= 2) {
        // Principal direction by power iteration on the covariance (d x d, d is small).
        std::vector<double> mean(d, 0.0), cov(d * d, 0.0), centred(d);
        const std::size_t step = std::max<std::size_t>(1, n / 20000);  // a sample is plenty for a direction
        std::size_t used = 0;
        for (std::size_t r = 0; r < n; r += step, ++used)
            for (std::size_t j = 0; j < d; ++j) mean[j] += data_[r * d + j];
        for (double& m : mean) m /= static_cast<double>(used);
        for (std::size_t r = 0; r < n; r += step) {
            for (std::size_t j = 0; j < d; ++j) centred[j] = data_[r * d + j] - mean[j];
            for (std::size_t a = 0; a < d; ++a)
                for (std::size_t b = a; b < d; ++b) cov[a * d + b] += centred[a] * centred[b];
        }
        for (std::size_t a = 0; a < d; ++a)
            for (std::size_t b = 0; b < a; ++b) cov[a * d + b] = cov[b * d + a];
        std::vector<double> v(d, 1.0 / std::sqrt(static_cast<double>(d))), next(d);
        for (int it = 0; it < 100; ++it) {
            for (std::size_t a = 0; a < d; ++a) {
                double s = 0.0;
                for (std::size_t b = 0; b < d; ++b) s += cov[a * d + b] * v[b];
                next[a] = s;
            }
            const double norm = std::sqrt(std::inner_product(next.begin(), next.end(), next.begin(), 0.0));
            if (!(norm > 0.0)) break;  // zero covariance: keep the axis
            for (std::size_t a = 0; a < d; ++a) v[a] = next[a] / norm;
            direction_ = v;
        }
    }

    std::vector<double> key(n);
    for (std::size_t r = 0; r < n; ++r) {
        double s = 0.0;
        for (std::size_t j = 0; j < d; ++j) s += direction_[j] * data_[r * d + j];
        key[r] = s;
    }
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key[a] < key[b]; });

    std::vector<float> data(n * d);
    std::vector<std::int64_t> ids(n);
    std::vector<std::int32_t> groups(n);
    key_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        std::copy_n(data_.begin() + static_cast<std::ptrdiff_t>(order[i] * d), d, data.begin() + static_cast<std::ptrdiff_t>(i * d));
        ids[i] = ids_[order[i]];
        groups[i] = groups_[order[i]];
        key_[i] = key[order[i]];
    }
    data_ = std::move(data);
    ids_ = std::move(ids);
    groups_ = std::move(groups);
    built_ = true;
}

std::vector<NnIndex::Hit> NnIndex::search(const float* vector, const Query& query) const {
    ensureBuilt();
    const std::size_t n = ids_.size();
    const auto d = static_cast<std::size_t>(dims_);
    TopK top(query.k);
    last_visited_ = 0;

    double qkey = 0.0;
    for (std::size_t j = 0; j < d; ++j) qkey += direction_[j] * vector[j];
    // Rounding slack on the projection bound (the keys are double sums of float products).
    const auto gapTooLarge = [&](double gap) {
        const double bound = top.bound();
        return gap * gap > bound * (1.0 + 1e-6) + 1e-9;  // distances are float sums: ~1e-7 relative
    };

    std::size_t right = static_cast<std::size_t>(std::lower_bound(key_.begin(), key_.end(), qkey) - key_.begin());
    std::size_t left = right;  // rows [left, right) visited; next candidates left-1 and right
    bool left_open = left > 0, right_open = right < n;
    while (left_open || right_open) {
        bool take_right;
        if (left_open && right_open) {
            take_right = key_[right] - qkey <= qkey - key_[left - 1];
        } else {
            take_right = right_open;
        }
        const std::size_t row = take_right ? right : left - 1;
        const double gap = std::abs(key_[row] - qkey);
        if (gapTooLarge(gap)) break;  // the other side's gap is at least as large
        if (take_right) {
            ++right;
            right_open = right < n;
        } else {
            --left;
            left_open = left > 0;
        }
        if (query.group >= 0 && groups_[row] != query.group) continue;
        if (ids_[row] == query.exclude_id) continue;
        ++last_visited_;
        const double bound = top.bound();
        const double d2 = partialDistance2(vector, data_.data() + row * d, dims_, bound);
        if (d2 <= bound) top.offer(d2, ids_[row]);
    }
    return top.hits();
}

std::vector<NnIndex::Hit> NnIndex::searchBruteForce(const float* vector, const Query& query) const {
    const auto d = static_cast<std::size_t>(dims_);
    TopK top(query.k);
    for (std::size_t row = 0; row < ids_.size(); ++row) {
        if (query.group >= 0 && groups_[row] != query.group) continue;
        if (ids_[row] == query.exclude_id) continue;
        top.offer(partialDistance2(vector, data_.data() + row * d, dims_, std::numeric_limits<double>::infinity()),
                  ids_[row]);
    }
    return top.hits();
}

}  // namespace grasp::handpose
