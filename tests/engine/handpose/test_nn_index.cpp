// Exact nearest neighbours: the pruned search equals a brute-force scan (ids and distances) on data
// shaped like HLAC counts and on isotropic noise, with groups, exclusion, ties and duplicates.
#include "handpose/nn_index.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <thread>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

namespace grasp::handpose {
namespace {

// Correlated, similar-sized counts like HLAC's (one scale factor per row plus noise), or isotropic.
NnIndex makeIndex(int n, int d, bool correlated, unsigned seed, int groups = 1) {
    std::mt19937 rng(seed);
    std::normal_distribution<float> noise(0.0f, 1.0f);
    std::uniform_real_distribution<float> scale(500.0f, 3000.0f);
    NnIndex index(d);
    std::vector<float> v(static_cast<std::size_t>(d));
    for (int i = 0; i < n; ++i) {
        const float s = scale(rng);
        for (int j = 0; j < d; ++j)
            v[static_cast<std::size_t>(j)] = correlated ? s * (1.0f - 0.01f * j) + 40.0f * noise(rng) : noise(rng);
        index.add(i, v.data(), i % groups);
    }
    index.build();
    return index;
}

std::vector<float> randomQuery(int d, bool correlated, std::mt19937& rng) {
    std::normal_distribution<float> noise(0.0f, 1.0f);
    const float s = std::uniform_real_distribution<float>(400.0f, 3100.0f)(rng);
    std::vector<float> q(static_cast<std::size_t>(d));
    for (int j = 0; j < d; ++j)
        q[static_cast<std::size_t>(j)] = correlated ? s * (1.0f - 0.01f * j) + 40.0f * noise(rng) : noise(rng);
    return q;
}

void expectSame(const std::vector<NnIndex::Hit>& got, const std::vector<NnIndex::Hit>& want) {
    ASSERT_EQ(got.size(), want.size());
    for (std::size_t i = 0; i < got.size(); ++i) {
        EXPECT_EQ(got[i].id, want[i].id) << "rank " << i;
        EXPECT_EQ(got[i].distance, want[i].distance) << "rank " << i;
    }
}

TEST(NnIndex, EqualsBruteForce) {
    for (const bool correlated : {true, false}) {
        for (const int d : {6, 25, 75}) {
            const NnIndex index = makeIndex(3000, d, correlated, 11u + static_cast<unsigned>(d), 4);
            std::mt19937 rng(5);
            for (int t = 0; t < 60; ++t) {
                const auto q = randomQuery(d, correlated, rng);
                NnIndex::Query query;
                query.k = 1 + t % 7;
                query.group = t % 3 == 0 ? t % 4 : -1;
                query.exclude_id = t % 5 == 0 ? t * 13 : -1;
                expectSame(index.search(q.data(), query), index.searchBruteForce(q.data(), query));
            }
        }
    }
}

// Rows of one of several shapes, to exercise the bounds where they are tight or fragile.
enum class Shape { Correlated, Isotropic, SmallIntegers, Duplicated, FarFromOrigin, Tiny, MixedScales };

std::vector<float> shapedRow(Shape shape, int d, std::mt19937& rng) {
    std::normal_distribution<float> noise(0.0f, 1.0f);
    std::uniform_int_distribution<int> small(0, 2);
    const float s = std::uniform_real_distribution<float>(500.0f, 3000.0f)(rng);
    std::vector<float> v(static_cast<std::size_t>(d));
    for (int j = 0; j < d; ++j) {
        float& x = v[static_cast<std::size_t>(j)];
        switch (shape) {
            case Shape::Correlated: x = s * (1.0f - 0.01f * j) + 40.0f * noise(rng); break;
            case Shape::Isotropic: x = noise(rng); break;
            case Shape::SmallIntegers: x = static_cast<float>(small(rng)); break;  // many exact ties
            case Shape::Duplicated: x = static_cast<float>(small(rng)) * 0.5f + 3.0f; break;
            case Shape::FarFromOrigin: x = 1.0e6f + noise(rng); break;  // spread << offset
            case Shape::Tiny: x = 1.0e-22f * noise(rng); break;         // squares are float subnormals
            case Shape::MixedScales: x = (j % 3 == 0 ? 1.0e4f : 1.0e-2f) * noise(rng); break;
        }
    }
    return v;
}

// search() against searchBruteForce() on random indexes of every shape: random sizes and dimensions,
// repeated ids, groups, exclusions, k = 1, 5 and others, queries that are copies of rows (distance 0,
// ties), near copies, fresh rows and far-away points.
TEST(NnIndex, RandomisedEqualsBruteForce) {
    const std::vector<Shape> shapes = {Shape::Correlated,    Shape::Isotropic, Shape::SmallIntegers, Shape::Duplicated,
                                       Shape::FarFromOrigin, Shape::Tiny,      Shape::MixedScales};
    const std::vector<int> dims = {1, 2, 3, 7, 8, 9, 16, 17, 25, 33, 75};
    int queries = 0;
    for (unsigned seed = 1; seed <= 6; ++seed) {
        std::mt19937 rng(seed);
        for (const Shape shape : shapes) {
            const int d = dims[rng() % dims.size()];
            const int n = 1 + static_cast<int>(rng() % (seed % 2 == 0 ? 40u : 2500u));
            const int groups = 1 + static_cast<int>(rng() % 4);
            const bool repeated_ids = rng() % 2 == 0;
            NnIndex index(d);
            std::vector<std::vector<float>> rows;
            std::vector<std::int64_t> ids;
            for (int i = 0; i < n; ++i) {
                // Duplicated: every other row repeats an earlier one exactly.
                rows.push_back(shape == Shape::Duplicated && i > 0 && i % 2 == 1 ? rows[rng() % rows.size()]
                                                                                 : shapedRow(shape, d, rng));
                const auto repeated = static_cast<std::int64_t>(rng() % static_cast<unsigned>(n / 2 + 1));
                ids.push_back(repeated_ids ? repeated : 1000 - i);  // ids below 0 too
                index.add(ids.back(), rows.back().data(), static_cast<int>(rng() % static_cast<unsigned>(groups)));
            }
            if (rng() % 2 == 0) index.build();  // else search() builds it
            for (int t = 0; t < 40; ++t) {
                std::vector<float> q;
                switch (t % 4) {
                    case 0: q = rows[rng() % rows.size()]; break;  // a row itself
                    case 1:
                        q = rows[rng() % rows.size()];
                        for (float& x : q) x = std::nextafter(x, 2.0f * x + 1.0f);  // one ulp away
                        break;
                    case 2: q = shapedRow(shape, d, rng); break;
                    default:
                        q = shapedRow(shape, d, rng);
                        for (float& x : q) x = x * 50.0f + 7.0f;  // outside the rows' range
                }
                NnIndex::Query query;
                query.k = t % 3 == 0 ? 1 : t % 3 == 1 ? 5 : 1 + static_cast<int>(rng() % 12);
                query.group = t % 5 < 2 ? -1 : static_cast<int>(rng() % static_cast<unsigned>(groups + 1));
                query.exclude_id = t % 2 == 0 ? ids[rng() % ids.size()] : -1;
                SCOPED_TRACE("seed " + std::to_string(seed) + " shape " + std::to_string(static_cast<int>(shape)) +
                             " n " + std::to_string(n) + " d " + std::to_string(d) + " query " + std::to_string(t));
                expectSame(index.search(q.data(), query), index.searchBruteForce(q.data(), query));
                ++queries;
            }
        }
    }
    EXPECT_EQ(queries, 6 * 7 * 40);
}

// Several threads searching one shared index (built lazily by the first of them) get the brute-force
// answers; lastVisited() stays callable meanwhile.
TEST(NnIndex, ConcurrentSearchesOnOneIndex) {
    NnIndex index(25);
    std::mt19937 rng(77);
    for (int i = 0; i < 4000; ++i) {
        const auto v = shapedRow(Shape::Correlated, 25, rng);
        index.add(i, v.data(), i % 3);
    }
    std::vector<std::vector<float>> qs;
    for (int t = 0; t < 64; ++t) qs.push_back(shapedRow(Shape::Correlated, 25, rng));
    std::vector<int> mismatches(4, 0);
    std::vector<std::thread> threads;
    for (int w = 0; w < 4; ++w) {
        threads.emplace_back([&, w] {
            for (int t = 0; t < 64; ++t) {
                const NnIndex::Query query{1 + (t + w) % 5, t % 4 == 3 ? -1 : t % 3, -1};
                const auto got = index.search(qs[static_cast<std::size_t>(t)].data(), query);
                (void)index.lastVisited();
                const auto want = index.searchBruteForce(qs[static_cast<std::size_t>(t)].data(), query);
                bool same = got.size() == want.size();
                for (std::size_t i = 0; same && i < got.size(); ++i)
                    same = got[i].id == want[i].id && got[i].distance == want[i].distance;
                mismatches[static_cast<std::size_t>(w)] += same ? 0 : 1;
            }
        });
    }
    for (auto& t : threads) t.join();
    for (int w = 0; w < 4; ++w) EXPECT_EQ(mismatches[static_cast<std::size_t>(w)], 0) << "thread " << w;
    EXPECT_GT(index.lastVisited(), 0u);
}

TEST(NnIndex, CopiesAndMovesKeepTheRows) {
    const NnIndex original = makeIndex(500, 9, true, 21, 2);
    std::mt19937 rng(3);
    const auto q = randomQuery(9, true, rng);
    const NnIndex::Query query{3, -1, -1};
    const auto want = original.searchBruteForce(q.data(), query);

    NnIndex copy(original);
    expectSame(copy.search(q.data(), query), want);
    NnIndex assigned(4);
    assigned = original;
    expectSame(assigned.search(q.data(), query), want);
    EXPECT_EQ(assigned.dims(), 9);

    NnIndex moved(std::move(copy));
    expectSame(moved.search(q.data(), query), want);
    NnIndex move_assigned;
    move_assigned = std::move(moved);
    expectSame(move_assigned.search(q.data(), query), want);
    EXPECT_EQ(move_assigned.size(), 500u);

    // A moved-from index is empty and still usable.
    EXPECT_EQ(moved.size(), 0u);
    EXPECT_TRUE(moved.search(q.data(), query).empty());
    moved.add(42, q.data());
    const auto hits = moved.search(q.data(), query);
    ASSERT_EQ(hits.size(), 1u);
    EXPECT_EQ(hits[0].id, 42);
    EXPECT_EQ(hits[0].distance, 0.0);

    // Adding to a copy does not change the original.
    assigned.add(7, q.data());
    EXPECT_EQ(assigned.search(q.data(), {1, -1, -1})[0].id, 7);
    expectSame(original.search(q.data(), query), want);
}

TEST(NnIndex, PrunesOnCorrelatedData) {
    const NnIndex index = makeIndex(20000, 25, true, 3);
    std::mt19937 rng(9);
    std::size_t visited = 0;
    for (int t = 0; t < 50; ++t) {
        const auto q = randomQuery(25, true, rng);
        index.search(q.data(), {});
        visited += index.lastVisited();
    }
    EXPECT_LT(visited / 50, 20000u / 10) << "the projection bound should skip most rows";
}

TEST(NnIndex, TiesGoToTheSmallerIdAndDuplicatesAreFound) {
    NnIndex index(3);
    const float a[] = {1, 2, 3}, b[] = {1, 2, 3}, c[] = {4, 4, 4};
    index.add(7, c);
    index.add(5, a);
    index.add(2, b);
    const auto hits = index.search(a, {2, -1, -1});
    ASSERT_EQ(hits.size(), 2u);
    EXPECT_EQ(hits[0].id, 2);
    EXPECT_EQ(hits[1].id, 5);
    EXPECT_EQ(hits[0].distance, 0.0);
    const auto excluded = index.search(a, {1, -1, 2});
    ASSERT_EQ(excluded.size(), 1u);
    EXPECT_EQ(excluded[0].id, 5);
}

TEST(NnIndex, NoResultWhenNothingQualifies) {
    NnIndex empty(4);
    const float q[] = {0, 0, 0, 0};
    EXPECT_TRUE(empty.search(q, {}).empty());
    NnIndex one(4);
    one.add(1, q, 2);
    EXPECT_TRUE(one.search(q, {1, 3, -1}).empty()) << "no row in group 3";
    EXPECT_TRUE(one.search(q, {1, -1, 1}).empty()) << "the only row excluded";
    EXPECT_EQ(one.search(q, {5, -1, -1}).size(), 1u) << "fewer rows than k";
}

}  // namespace
}  // namespace grasp::handpose
