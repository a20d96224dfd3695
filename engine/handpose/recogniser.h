// The pre-grasp hand-pose recogniser: HLAC vectors of labelled examples, an optional linear map
// (per-vector normalisation, per-dimension standardisation, linear discriminant analysis) and exact
// k-nearest-neighbour search in the mapped space, restricted to the query's approach group.
//
// "paper" mode is the method of the paper (HLAC-25, r = 1, valid border, raw counts, Euclidean 1-NN in
// the approach group); "best" is ours, chosen by the measurements in docs/database.md.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "handpose/feature_set.h"
#include "handpose/nn_index.h"

namespace grasp::handpose {

/// The approach group of a demonstration (interfaces.md, truth.json "approach_group"), or None when
/// unknown (imported images).
enum class ApproachGroup { None = 0, X = 1, Y = 2, Z = 3 };

std::string groupName(ApproachGroup group);  ///< "none", "x", "y", "z"
/// Accepts "x", "y", "z", "none" and "" (= none), any case. Throws grasp::InputError otherwise.
ApproachGroup parseApproachGroup(const std::string& text);

/// How the recogniser maps stored vectors and compares them. Defaults = paper mode.
struct RecogniserOptions {
    /// Which stored vectors it reads (widths, border).
    FeatureSet features;
    /// Per-vector scaling (Raw, PerArea or L2; PerPixel is refused: the vectors carry no image size).
    HlacNormalisation normalisation = HlacNormalisation::Raw;
    /// Per-dimension z-score with the statistics of the examples.
    bool standardise = false;
    /// Project onto the linear discriminants (classes - 1 of them, at most the dimension).
    bool lda = false;
    /// Ridge added to the within-class scatter before LDA, relative to its mean diagonal.
    double lda_ridge = 1e-4;
    /// Neighbours that vote (majority; a tie goes to the tied label with the nearest member).
    int k = 1;
    /// Compare only with examples of the query's approach group (when the query has one).
    bool restrict_to_group = true;

    static RecogniserOptions paper();
    static RecogniserOptions best();
    /// One line, e.g. "hlac25_r1_valid raw 1-NN".
    std::string describe() const;
};

/// A labelled example: `features` are the raw vector of options.features (FeatureSet::compute).
struct Example {
    std::int64_t id = -1;
    std::string label;
    ApproachGroup group = ApproachGroup::None;
    std::vector<float> features;
};

struct Neighbour {
    std::int64_t id = -1;
    std::string label;
    double distance = 0.0;  ///< Euclidean, in the recogniser's mapped space
};

struct Recognition {
    std::string label;
    int votes = 0;                      ///< neighbours that voted for `label`
    std::vector<Neighbour> neighbours;  ///< nearest first; neighbours[0] is "the" neighbour
};

/// Fitted map: y = W^T * D * (normalise(x) - mean) (D = 1/std when standardising, W = LDA or identity).
struct FeatureMap;

class Recogniser {
public:
    /// Fits the map on `examples` and indexes them. Throws grasp::InputError when an example's vector
    /// does not have options.features.dims() values, or options are invalid (k < 1, PerPixel).
    /// An empty example list is allowed: every recognise() then gives no result.
    Recogniser(RecogniserOptions options, std::vector<Example> examples);
    ~Recogniser();
    Recogniser(Recogniser&&) noexcept;
    Recogniser& operator=(Recogniser&&) noexcept;

    const RecogniserOptions& options() const { return options_; }
    std::size_t size() const { return examples_.size(); }
    int mappedDims() const;

    /// Recognises a raw vector. No result (std::nullopt) when no example is eligible (empty database,
    /// nothing in the query's group). `exclude_id` skips one example (leave-one-out).
    std::optional<Recognition> recognise(const std::vector<float>& features, ApproachGroup group,
                                         std::int64_t exclude_id = -1) const;
    /// The k nearest examples (nearest first), under the same rules.
    std::vector<Neighbour> neighbours(const std::vector<float>& features, ApproachGroup group, int k,
                                      std::int64_t exclude_id = -1) const;
    /// A raw vector in the space distances are measured in.
    std::vector<float> map(const std::vector<float>& features) const;

private:
    RecogniserOptions options_;
    std::vector<Example> examples_;
    std::unique_ptr<FeatureMap> map_;
    NnIndex index_;
    std::vector<std::pair<std::int64_t, std::int64_t>> index_of_id_;  // (example id, example index), sorted
};

/// Cross-validation: examples with fold[i] == f are recognised by a recogniser fitted on all the
/// others, for each fold f in turn (their own statistics never enter standardisation or LDA). Returns
/// one entry per example (no result where nothing was eligible). With more than kHonestFoldLimit
/// folds and a fitted map, the map is fitted once on all examples (the held-out example is still
/// excluded from the neighbours) to keep it O(N^2); the effect is negligible at that size.
/// `progress(done, total)` is called per fold; returning false stops early (the rest: no result).
inline constexpr int kHonestFoldLimit = 3000;
std::vector<std::optional<Recognition>> crossValidate(const RecogniserOptions& options,
                                                      const std::vector<Example>& examples,
                                                      const std::vector<int>& fold,
                                                      const std::function<bool(int, int)>& progress = {});

/// Leave-one-out: crossValidate with one fold per example.
std::vector<std::optional<Recognition>> leaveOneOut(const RecogniserOptions& options,
                                                    const std::vector<Example>& examples,
                                                    const std::function<bool(int, int)>& progress = {});

}  // namespace grasp::handpose
