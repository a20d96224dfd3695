// Skin colour: a default rule that holds across skin tones and rejects light wood, and a colour
// model learned from labelled pixels that a project can store.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

namespace grasp::perception {

/// The default rule, in HSV (hue in degrees, saturation and value in 0..1, on the 8-bit colour as
/// stored). Skin tones from very light to very dark share a narrow band of hue (orange-red) at
/// moderate saturation, while their lightness varies a lot, so the rule bounds hue and saturation and
/// value only loosely. Measured on the virtual Kinect's eleven demo recordings (docs/observation.md):
/// hand pixels peak at 19-25 degrees (the lightest tone at 23-25), the light-wood table at 29-34 with
/// 0.3 % of it below 27. A plain RGB rule (R > G > B, R > 95, ...) marks most of the wood as skin.
struct SkinRule {
    double hue_min_deg = 1.0;
    double hue_max_deg = 27.0;
    double saturation_min = 0.18;
    double saturation_max = 0.72;
    double value_min = 0.08;  ///< darker pixels have no reliable hue
    double value_max = 1.0;
    /// Chroma, max - min of R, G, B (8-bit): dim, greyish surfaces (a brown carpet in shade) have the
    /// hue of skin but little colour; skin, even dark skin in shade, keeps more (measured: 89 % of the
    /// darker demo hands' pixels are at 32 or more, 1.3 % of the carpet scene's points).
    double chroma_min = 32.0;

    bool operator()(std::uint8_t b, std::uint8_t g, std::uint8_t r) const {
        // Inline, the integer tests turn most pixels away before any division.
        const int mx = std::max({r, g, b}), mn = std::min({r, g, b});
        if (mx != r || mx == mn) return false;  // skin hues lie between red and yellow: red is the largest
        if (mx - mn < chroma_min) return false;
        return valueSaturationHue(mx, mn, g, b);
    }

private:
    bool valueSaturationHue(int mx, int mn, std::uint8_t g, std::uint8_t b) const;
};

/// The rule compiled to integer bounds, for the per-pixel loops: no division and no floating point,
/// and by construction the same answer as SkinRule for every 8-bit colour (tests check all 16.7
/// million). For fixed max the saturation grows with the chroma, and for fixed chroma the hue grows
/// with G - B, so each bound is an interval found by trying every value.
class SkinLookup {
public:
    explicit SkinLookup(const SkinRule& rule);

    bool operator()(std::uint8_t b, std::uint8_t g, std::uint8_t r) const {
        if (r < g || r < b) return false;  // red is the largest
        const int chroma = r - std::min(g, b);
        if (!value_ok_[r] || chroma < chroma_lo_[r] || chroma > chroma_hi_[r]) return false;
        const int hue_step = int(g) - int(b);
        return hue_step >= hue_lo_[chroma] && hue_step <= hue_hi_[chroma];
    }

private:
    // Per max (= R): whether the value passes, and the chroma interval that passes the chroma and
    // saturation bounds. Per chroma: the interval of G - B whose hue passes.
    std::array<bool, 256> value_ok_{};
    std::array<std::int16_t, 256> chroma_lo_{}, chroma_hi_{}, hue_lo_{}, hue_hi_{};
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
