// The recogniser on constructed data with known answers: group restriction, voting, LDA finding the
// one discriminative direction among noisy ones, honest cross-validation, bad input.
#include "handpose/recogniser.h"

#include <random>

#include <gtest/gtest.h>

#include "core/errors.h"

namespace grasp::handpose {
namespace {

// 25-dim vectors: class c puts its mean at 10 * c on dimension 0 (spread 1) and large shared
// noise (spread 50) on every other dimension.
std::vector<Example> noisyClasses(int per_class, int classes, unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<float> small(0, 1), large(0, 50);
    std::vector<Example> out;
    for (int c = 0; c < classes; ++c) {
        for (int i = 0; i < per_class; ++i) {
            Example e;
            e.id = static_cast<std::int64_t>(out.size()) + 1;
            e.label = "c" + std::to_string(c);
            e.features.resize(25);
            e.features[0] = 1000.0f + 10.0f * c + small(rng);
            for (int j = 1; j < 25; ++j) e.features[static_cast<std::size_t>(j)] = 1000.0f + large(rng);
            out.push_back(e);
        }
    }
    return out;
}

double accuracy(const std::vector<Example>& examples, const std::vector<std::optional<Recognition>>& r) {
    int correct = 0;
    for (std::size_t i = 0; i < r.size(); ++i) correct += r[i] && r[i]->label == examples[i].label;
    return static_cast<double>(correct) / static_cast<double>(r.size());
}

TEST(Recogniser, LdaFindsTheDiscriminativeDirection) {
    const auto examples = noisyClasses(40, 3, 1);
    RecogniserOptions raw = RecogniserOptions::paper();
    RecogniserOptions lda = raw;
    lda.standardise = true;
    lda.lda = true;
    const double raw_acc = accuracy(examples, leaveOneOut(raw, examples));
    const double lda_acc = accuracy(examples, leaveOneOut(lda, examples));
    EXPECT_LT(raw_acc, 0.7) << "the noise dimensions should swamp raw Euclidean distance";
    EXPECT_GT(lda_acc, 0.95);
    EXPECT_EQ(Recogniser(lda, examples).mappedDims(), 2) << "classes - 1 discriminants";
}

TEST(Recogniser, CrossValidationFitsWithoutTheHeldOutFold) {
    // Each fold's answer equals a recogniser fitted from scratch on the other examples only.
    const auto examples = noisyClasses(8, 3, 2);
    RecogniserOptions o;
    o.standardise = true;
    o.lda = true;
    o.k = 3;
    std::vector<int> fold;
    for (std::size_t i = 0; i < examples.size(); ++i) fold.push_back(static_cast<int>(i % 4));
    for (const bool loo : {true, false}) {
        const auto results = loo ? leaveOneOut(o, examples) : crossValidate(o, examples, fold);
        ASSERT_EQ(results.size(), examples.size());
        for (std::size_t i = 0; i < examples.size(); ++i) {
            std::vector<Example> rest;
            for (std::size_t j = 0; j < examples.size(); ++j)
                if (loo ? j != i : fold[j] != fold[i]) rest.push_back(examples[j]);
            const auto want = Recogniser(o, rest).recognise(examples[i].features, examples[i].group);
            ASSERT_TRUE(want && results[i]);
            EXPECT_EQ(results[i]->label, want->label) << "example " << i;
            ASSERT_EQ(results[i]->neighbours.size(), want->neighbours.size());
            for (std::size_t k = 0; k < want->neighbours.size(); ++k) {
                EXPECT_EQ(results[i]->neighbours[k].id, want->neighbours[k].id) << "example " << i;
                EXPECT_NEAR(results[i]->neighbours[k].distance, want->neighbours[k].distance,
                            1e-4 * (1.0 + want->neighbours[k].distance));
            }
        }
    }
}

TEST(Recogniser, RestrictsToTheApproachGroup) {
    std::vector<Example> examples;
    const auto add = [&](std::int64_t id, const std::string& label, ApproachGroup g, float v) {
        Example e;
        e.id = id;
        e.label = label;
        e.group = g;
        e.features.assign(25, v);
        examples.push_back(e);
    };
    add(1, "near-x", ApproachGroup::X, 10.0f);
    add(2, "far-y", ApproachGroup::Y, 50.0f);
    add(3, "none", ApproachGroup::None, 11.0f);
    const Recogniser r(RecogniserOptions::paper(), examples);
    const std::vector<float> q(25, 12.0f);
    EXPECT_EQ(r.recognise(q, ApproachGroup::None)->label, "none");
    EXPECT_EQ(r.recognise(q, ApproachGroup::X)->label, "near-x");
    const auto y = r.recognise(q, ApproachGroup::Y);
    ASSERT_TRUE(y);
    EXPECT_EQ(y->label, "far-y");
    EXPECT_EQ(y->neighbours.front().id, 2);
    EXPECT_NEAR(y->neighbours.front().distance, 38.0 * 5.0, 1e-3);  // sqrt(25) * 38
    EXPECT_FALSE(r.recognise(q, ApproachGroup::Z)) << "nothing in group z: no result";
    RecogniserOptions all = RecogniserOptions::paper();
    all.restrict_to_group = false;
    EXPECT_EQ(Recogniser(all, examples).recognise(q, ApproachGroup::Z)->label, "none");
    EXPECT_FALSE(Recogniser(RecogniserOptions::paper(), {}).recognise(q, ApproachGroup::None));
}

TEST(Recogniser, MajorityVoteWithTiesToTheNearest) {
    std::vector<Example> examples;
    const float values[] = {1, 2, 3, 4, 5};
    const char* labels[] = {"a", "b", "b", "a", "c"};
    for (int i = 0; i < 5; ++i) {
        Example e;
        e.id = i + 1;
        e.label = labels[i];
        e.features.assign(25, values[i]);
        examples.push_back(e);
    }
    RecogniserOptions o;
    o.k = 3;
    const Recogniser r(o, examples);
    const auto got = r.recognise(std::vector<float>(25, 2.4f), ApproachGroup::None);  // b(2), b(3), a(1)
    ASSERT_TRUE(got);
    EXPECT_EQ(got->label, "b");
    EXPECT_EQ(got->votes, 2);
    o.k = 2;
    EXPECT_EQ(Recogniser(o, examples).recognise(std::vector<float>(25, 3.6f), ApproachGroup::None)->label, "a")
        << "a(4) and b(3) tie with one vote; a is nearer";
}

TEST(Recogniser, RejectsBadInput) {
    Example e;
    e.id = 1;
    e.label = "x";
    e.features.assign(24, 0.0f);
    EXPECT_THROW(Recogniser(RecogniserOptions::paper(), {e}), InputError);
    RecogniserOptions o;
    o.k = 0;
    EXPECT_THROW(Recogniser(o, {}), InputError);
    o = RecogniserOptions::paper();
    o.normalisation = HlacNormalisation::PerPixel;
    EXPECT_THROW(Recogniser(o, {}), InputError);
    const Recogniser r(RecogniserOptions::paper(), {});
    EXPECT_THROW(r.recognise(std::vector<float>(3, 0.0f), ApproachGroup::None), InputError);
}

TEST(FeatureSet, NamesRoundTrip) {
    FeatureSet s;
    EXPECT_EQ(s.name(), "hlac25_r1_valid");
    s.widths = {1, 2, 3};
    s.border = HlacBorder::ZeroPad;
    EXPECT_EQ(s.name(), "hlac25_r1-2-3_pad");
    EXPECT_EQ(parseFeatureSet(s.name()), s);
    EXPECT_EQ(s.dims(), 75);
    EXPECT_THROW(parseFeatureSet("hlac25_r1_diagonal"), InputError);
    EXPECT_THROW(parseFeatureSet("sift"), InputError);
    EXPECT_THROW(parseWidthList("1,,2"), InputError);
    EXPECT_THROW(parseWidthList("0"), InputError);
    EXPECT_EQ(parseWidthList("3,1"), (std::vector<int>{3, 1}));
}

}  // namespace
}  // namespace grasp::handpose
