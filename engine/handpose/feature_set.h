// Named HLAC feature sets: which displacement widths and which border rule make up a stored vector.
// The name is what the database keys features by (docs/database.md), e.g. "hlac25_r1_valid" or
// "hlac25_r1-2-3_valid"; parseFeatureSet() reads it back.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "handpose/hlac.h"
#include "handpose/silhouette.h"

namespace grasp::handpose {

/// Bumped whenever the counts a FeatureSet computes for the same image change (a fix in hlac.cpp);
/// the database then recomputes every stored vector of every set.
inline constexpr int kHlacAlgorithmVersion = 1;

/// The raw HLAC counts of each width, concatenated in the order of `widths` (25 values per width),
/// of the image prepared as `prep` says.
struct FeatureSet {
    std::vector<int> widths{1};  ///< displacement widths r in pixels, each >= 1
    HlacBorder border = HlacBorder::Valid;
    SilhouettePrep prep = SilhouettePrep::None;

    /// "hlac25_r<w1>-<w2>..._<valid|pad>[_clean|_norm|_both|_scale]", e.g. "hlac25_r1_valid", "hlac25_r1-2-3_pad_norm".
    std::string name() const;
    int dims() const {
        const int images = prep == SilhouettePrep::CleanAndNormalised ? 2 : 1;
        return static_cast<int>(widths.size()) * kHlac25Size * images;
    }
    /// Raw counts as float (exact up to 2^24, i.e. images up to 4096x4096). Throws as hlac25Counts().
    std::vector<float> compute(const cv::Mat& binary) const;

    bool operator==(const FeatureSet& other) const {
        return widths == other.widths && border == other.border && prep == other.prep;
    }
};

/// Parses a name made by FeatureSet::name(). Throws grasp::InputError naming the problem.
FeatureSet parseFeatureSet(const std::string& name);

/// Parses "1,2,3" into widths. Throws grasp::InputError when an entry is not an integer >= 1.
std::vector<int> parseWidthList(const std::string& text);

/// "valid" or "pad" (also accepted on input: "zero", "zeropad"). Throws grasp::InputError otherwise.
HlacBorder parseBorder(const std::string& text);
std::string borderName(HlacBorder border);

}  // namespace grasp::handpose
