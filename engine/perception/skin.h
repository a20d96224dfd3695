// Skin colour: a default rule that holds across skin tones and rejects light wood, and a colour
// model learned from labelled pixels that a project can store.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

namespace grasp::perception {

/// The default rule, in HSV (hue in degrees, saturation and value in 0..1, on the 8-bit colour as
/// stored). Skin tones from very light to very dark share a narrow band of hue (orange-red, about
/// 15-25 degrees) at moderate saturation, while their lightness varies a lot, so the rule bounds hue
/// and saturation tightly and value only loosely. Light wood sits at a yellower hue (about 30-40
/// degrees); a plain RGB rule (R > G > B, R > 95, ...) marks most of it as skin, this rule does not.
struct SkinRule {
    double hue_min_deg = 4.0;
    double hue_max_deg = 28.0;
    double saturation_min = 0.18;
    double saturation_max = 0.72;
    double value_min = 0.12;  ///< darker pixels have no reliable hue
    double value_max = 1.0;

    bool operator()(std::uint8_t b, std::uint8_t g, std::uint8_t r) const;
};

/// A CV_8UC1 mask (255 = skin) of a CV_8UC3 BGR image under `rule`.
cv::Mat skinMask(const cv::Mat& bgr, const SkinRule& rule = {});

/// A skin colour model learned from labelled pixels: histograms of (Cr, Cb) for skin and for
/// everything else, 32x32 bins; a pixel is skin when P(skin | Cr, Cb) >= threshold.
class SkinColourModel {
public:
    static constexpr int kBins = 32;

    /// Adds the pixels of a BGR image, labelled by a mask of the same size (non-zero = skin).
    /// Throws InputError when the sizes or types are wrong.
    void addSamples(const cv::Mat& bgr, const cv::Mat& skin_mask);
    bool trained() const { return skin_total_ > 0 && other_total_ > 0; }
    /// P(skin | colour) with Laplace smoothing; 0.5 for an untrained model.
    double skinProbability(std::uint8_t b, std::uint8_t g, std::uint8_t r) const;
    bool isSkin(std::uint8_t b, std::uint8_t g, std::uint8_t r) const { return skinProbability(b, g, r) >= threshold; }

    double threshold = 0.5;

    /// {"format": "grasp-studio-skin-model", "version": 1, bins, threshold, skin [..], other [..]}.
    nlohmann::json toJson() const;
    /// Throws InputError naming `file` and the field when the document is wrong.
    static SkinColourModel fromJson(const nlohmann::json& doc, const std::string& file);

private:
    static int bin(std::uint8_t b, std::uint8_t g, std::uint8_t r);
    std::vector<double> skin_ = std::vector<double>(kBins * kBins, 0.0);
    std::vector<double> other_ = std::vector<double>(kBins * kBins, 0.0);
    double skin_total_ = 0, other_total_ = 0;
};

}  // namespace grasp::perception
