// Exact Euclidean k-nearest-neighbour search over an in-memory, contiguous float matrix.
//
// Exact prunings keep a query far below a full scan on real feature data:
//  - build() rotates the rows into the principal axes of the data (an orthonormal basis, axes in
//    order of decreasing variance) and sorts them by the first axis, the key; since
//    |u.q - u.x| <= |q - x|, the scan walks outwards from the query's key, 4 rows at a time, and
//    stops on each side once the key gap alone exceeds the k-th best distance found so far;
//  - each row's rotated coordinates are also kept as 14-bit integer codes (one scale for all axes).
//    A visited row's code distance to the query is summed exactly with SIMD integer multiply-adds,
//    8 axes at a time, and the row is dropped as soon as that sum shows it cannot beat the k-th
//    best: the code distance over m axes is at most (rotated distance) / scale + sqrt(m), and the
//    limits also carry bounds on every rounding on the way;
//  - the rows left get their exact distance, from the stored (unrotated) floats, in the one
//    precision searchBruteForce() uses, so both report bit-identical distances.
// None of this changes the answer: results equal a brute-force scan, ties broken by the smaller id.
//
// Threads: search(), searchBruteForce(), lastVisited() and the const accessors may be called from
// several threads at once on one index (the lazy build() inside search() is serialised); add(),
// reserve(), build() and assignment must not run concurrently with anything else on the same index.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <vector>

namespace grasp::handpose {

class NnIndex {
public:
    /// A row found by search(): its id as given to add(), and its Euclidean distance (unitless,
    /// in the units of the vectors).
    struct Hit {
        std::int64_t id = -1;
        double distance = 0.0;
    };

    /// What search() looks for. `group` < 0 accepts every row, otherwise only rows added with that
    /// group tag; a row whose id equals `exclude_id` is skipped (leave-one-out).
    struct Query {
        int k = 1;
        int group = -1;
        std::int64_t exclude_id = -1;
    };

    explicit NnIndex(int dims = 0) : dims_(dims) {}
    NnIndex(const NnIndex& other);
    NnIndex(NnIndex&& other) noexcept;
    NnIndex& operator=(const NnIndex& other);
    NnIndex& operator=(NnIndex&& other) noexcept;
    ~NnIndex() = default;

    int dims() const { return dims_; }
    std::size_t size() const { return ids_.size(); }
    void reserve(std::size_t rows);

    /// Appends a row of dims() floats. Invalidates build(); ids need not be unique or ordered.
    void add(std::int64_t id, const float* vector, int group = 0);
    /// Sorts the rows for searching. search() calls it when needed; calling it once after the last
    /// add() keeps the first query fast.
    void build();

    /// The k nearest rows (fewer when fewer rows qualify), nearest first. An empty result is the
    /// "no result" answer (no row in the group). `vector` holds dims() floats.
    std::vector<Hit> search(const float* vector, const Query& query) const;
    /// The same answer by scanning every row with no pruning; for tests and benchmarks.
    std::vector<Hit> searchBruteForce(const float* vector, const Query& query) const;

    /// Rows visited (of the query's group, distance started) by the last search(); a measure of how
    /// well pruning worked. With several threads searching at once, the figure of one of the latest.
    std::size_t lastVisited() const { return last_visited_.load(std::memory_order_relaxed); }

private:
    void ensureBuilt() const;
    void buildLocked() const;
    void copyFrom(const NnIndex& other);
    void moveFrom(NnIndex& other) noexcept;

    int dims_ = 0;
    // Row-major, dims_ floats per row. After build() rows are in ascending key_ order.
    mutable std::vector<float> data_;
    mutable std::vector<std::int64_t> ids_;
    mutable std::vector<std::int32_t> groups_;
    // Built by build(), all in key_ order:
    mutable std::vector<double> mean_;     // dims_: the data's mean
    mutable std::vector<double> basis_;    // dims_ x dims_, row a = principal axis a (unit, orthogonal)
    mutable std::vector<double> key_;      // per row: its coordinate on axis 0 (double precision)
    mutable std::vector<double> code_lo_;  // dims_: the rotated coordinate that code 0 stands for
    mutable double code_scale_ = 1.0;      // rotated units per code step, the same for every axis
    // The codes in blocks of 4 rows and groups of 8 axes (nn_index.cpp says how they are laid out).
    mutable std::vector<std::int16_t> codes_;
    mutable double max_spread_ = 0.0;   // largest L1 distance of a row to mean_ (rounding bounds)
    mutable double basis_error_ = 0.0;  // largest |entry of basis basis^T - identity|
    mutable std::atomic<bool> built_{false};
    mutable std::mutex build_mutex_;
    mutable std::atomic<std::size_t> last_visited_{0};
};

}  // namespace grasp::handpose
