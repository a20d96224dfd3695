// Hand silhouettes as a real skin segmentation gives them, and the preparation that makes the
// recogniser indifferent to that: the mask cleaned (largest component, holes filled) and, if asked,
// turned and scaled by the hand's own moments. The same preparation runs on the database's samples and
// on the query (FeatureSet::prepare), so the two are always compared alike. The damage model is what
// `db eval --perturb` queries with: the faults another capture session shows.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace grasp::handpose {

enum class SilhouettePrep {
    None,        ///< the image as stored (the paper's method)
    Clean,       ///< the largest 8-connected hand component, its holes filled
    Normalised,  ///< cleaned, then turned so its main axis is vertical and scaled to one spread
    /// Both: the cleaned image's features, then the normalised one's (the hand's orientation in the
    /// ROI tells some types apart; the normalised shape holds across rotations and scales).
    CleanAndNormalised,
    /// Cleaned, then scaled to one spread and centred, not turned.
    Scaled,
};

/// "none", "clean", "norm", "both", "scale".
std::string prepName(SilhouettePrep prep);
/// Accepts the names prepName gives. Throws grasp::InputError otherwise.
SilhouettePrep parsePrep(const std::string& text);

/// The largest 8-connected component of `binary` (CV_8UC1, non-zero = hand) with every hole inside
/// it filled, 0/255, same size. An empty image stays empty.
cv::Mat cleanSilhouette(const cv::Mat& binary);

/// The cleaned silhouette turned about its centroid so that its main axis (second moments) is
/// vertical, the end with more of the hand (third moment along the axis) up, scaled so that the
/// root-mean-square distance of its pixels from the centroid is `spread` of the image's side, and
/// centred; `margin_px` border pixels are left zero. Same size as the input. Without `turn`, only
/// scaled and centred.
cv::Mat normaliseSilhouette(const cv::Mat& binary, double spread = 0.2, int margin_px = 4, bool turn = true);

/// The images whose features make up a prepared vector, in order: `binary` prepared as `prep` says
/// (two images for CleanAndNormalised).
std::vector<cv::Mat> prepareSilhouette(const cv::Mat& binary, SilhouettePrep prep);

/// What a real segmentation does to a silhouette that a clean one lacks, as drawn for one query.
struct SilhouetteDamage {
    double max_rotation_deg = 30.0;  ///< turned by up to this either way about its centroid
    double max_scale = 0.15;         ///< scaled by up to this either way
    int max_holes = 4;               ///< holes inside the hand, 1-3 px radius each
    double edge_flip = 0.3;          ///< each edge pixel (inside or out) flipped with this probability
    double speckle_out = 0.002;      ///< background pixels turned to hand
    double speckle_in = 0.01;        ///< hand pixels turned to background
};

/// `binary` damaged as `damage` says, drawn from `seed` alone (the same seed, the same damage).
cv::Mat damageSilhouette(const cv::Mat& binary, std::uint64_t seed, const SilhouetteDamage& damage = {});

}  // namespace grasp::handpose
