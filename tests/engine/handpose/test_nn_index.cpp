// Exact nearest neighbours: the pruned search equals a brute-force scan (ids and distances) on data
// shaped like HLAC counts and on isotropic noise, with groups, exclusion, ties and duplicates.
#include "handpose/nn_index.h"

#include <cmath>
#include <random>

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
        for (int j = 0; j < d; ++j) v[static_cast<std::size_t>(j)] = correlated ? s * (1.0f - 0.01f * j) + 40.0f * noise(rng) : noise(rng);
        index.add(i, v.data(), i % groups);
    }
    index.build();
    return index;
}

std::vector<float> randomQuery(int d, bool correlated, std::mt19937& rng) {
    std::normal_distribution<float> noise(0.0f, 1.0f);
    const float s = std::uniform_real_distribution<float>(400.0f, 3100.0f)(rng);
    std::vector<float> q(static_cast<std::size_t>(d));
    for (int j = 0; j < d; ++j) q[static_cast<std::size_t>(j)] = correlated ? s * (1.0f - 0.01f * j) + 40.0f * noise(rng) : noise(rng);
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
