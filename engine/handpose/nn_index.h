// Exact Euclidean k-nearest-neighbour search over an in-memory, contiguous float matrix.
//
// Two exact prunings keep a query far below a full scan on real feature data:
//  - rows are sorted by their projection onto the data's principal direction u (|u| = 1); since
//    |u.q - u.x| <= |q - x|, the scan walks outwards from the query's projection and stops on each
//    side once the projection gap alone exceeds the k-th best distance found so far;
//  - partial distances: a row's squared distance is accumulated 8 dimensions at a time and the row
//    is abandoned as soon as the partial sum exceeds the k-th best.
// Neither changes the answer: results equal a brute-force scan, ties broken by the smaller id.
#pragma once

#include <cstddef>
#include <cstdint>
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

    /// Rows visited (distance started) by the last search(); a measure of how well pruning worked.
    std::size_t lastVisited() const { return last_visited_; }

private:
    void ensureBuilt() const;

    int dims_ = 0;
    // Row-major, dims_ floats per row. After build() rows are in ascending key_ order.
    mutable std::vector<float> data_;
    mutable std::vector<std::int64_t> ids_;
    mutable std::vector<std::int32_t> groups_;
    mutable std::vector<double> key_;        // projection of each row on direction_
    mutable std::vector<double> direction_;  // unit principal direction
    mutable bool built_ = false;
    mutable std::size_t last_visited_ = 0;
};

}  // namespace grasp::handpose
