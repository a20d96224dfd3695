#include "handpose/silhouette.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <opencv2/imgproc.hpp>

#include "core/errors.h"

namespace grasp::handpose {

std::string prepName(SilhouettePrep prep) {
    switch (prep) {
        case SilhouettePrep::None: return "none";
        case SilhouettePrep::Clean: return "clean";
        case SilhouettePrep::Normalised: return "norm";
        case SilhouettePrep::CleanAndNormalised: return "both";
        case SilhouettePrep::Scaled: return "scale";
    }
    return "none";
}

SilhouettePrep parsePrep(const std::string& text) {
    for (SilhouettePrep p : {SilhouettePrep::None, SilhouettePrep::Clean, SilhouettePrep::Normalised,
                             SilhouettePrep::CleanAndNormalised, SilhouettePrep::Scaled})
        if (text == prepName(p)) return p;
    throw InputError("silhouette preparation '" + text + "' is not one of none, clean, norm, both, scale");
}

cv::Mat cleanSilhouette(const cv::Mat& binary) {
    cv::Mat mask = binary != 0, labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
    int largest = 0;
    for (int k = 1; k < n; ++k)
        if (largest == 0 || stats.at<int>(k, cv::CC_STAT_AREA) > stats.at<int>(largest, cv::CC_STAT_AREA)) largest = k;
    cv::Mat out = cv::Mat::zeros(binary.size(), CV_8UC1);
    if (largest == 0) return out;
    out.setTo(255, labels == largest);
    // Holes: background the outside cannot reach (flooded from a one-pixel frame around the image).
    cv::Mat framed;
    cv::copyMakeBorder(out, framed, 1, 1, 1, 1, cv::BORDER_CONSTANT, 0);
    cv::floodFill(framed, cv::Point(0, 0), 128, nullptr, 0, 0, 4);
    out.setTo(255, framed(cv::Rect(1, 1, out.cols, out.rows)) == 0);
    return out;
}

cv::Mat normaliseSilhouette(const cv::Mat& binary, double spread, int margin_px, bool turn) {
    const cv::Mat clean = cleanSilhouette(binary);
    const cv::Moments m = cv::moments(clean, true);
    if (m.m00 < 3) return clean;
    const double cx = m.m10 / m.m00, cy = m.m01 / m.m00;
    const double a = m.mu20 / m.m00, b = m.mu11 / m.m00, c = m.mu02 / m.m00;
    const double theta = 0.5 * std::atan2(2.0 * b, a - c);  // the main axis, from +x towards +y (down)
    const double ct = std::cos(theta), st = std::sin(theta);
    const double skew = ct * ct * ct * m.mu30 + 3 * ct * ct * st * m.mu21 + 3 * ct * st * st * m.mu12 +
                        st * st * st * m.mu03;
    const double axis = skew >= 0 ? theta : theta + M_PI;  // the longer tail (the fingers, mostly) goes up
    const double phi = turn ? -M_PI / 2 - axis : 0.0;
    const double rms = std::sqrt(std::max(a + c, 1e-9));
    const double s = spread * std::min(clean.cols, clean.rows) / rms;
    const double r00 = s * std::cos(phi), r01 = -s * std::sin(phi), r10 = s * std::sin(phi), r11 = s * std::cos(phi);
    const double ox = 0.5 * (clean.cols - 1), oy = 0.5 * (clean.rows - 1);
    const cv::Mat M = (cv::Mat_<double>(2, 3) << r00, r01, ox - r00 * cx - r01 * cy, r10, r11,
                       oy - r10 * cx - r11 * cy);
    cv::Mat turned;
    cv::warpAffine(clean, turned, M, clean.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0);
    cv::Mat out = turned >= 128;
    if (margin_px > 0) {
        const cv::Rect inside(margin_px, margin_px, out.cols - 2 * margin_px, out.rows - 2 * margin_px);
        cv::Mat kept = cv::Mat::zeros(out.size(), CV_8UC1);
        if (inside.width > 0 && inside.height > 0) out(inside).copyTo(kept(inside));
        out = kept;
    }
    return out;
}

std::vector<cv::Mat> prepareSilhouette(const cv::Mat& binary, SilhouettePrep prep) {
    switch (prep) {
        case SilhouettePrep::None: return {binary};
        case SilhouettePrep::Clean: return {cleanSilhouette(binary)};
        case SilhouettePrep::Normalised: return {normaliseSilhouette(binary)};
        case SilhouettePrep::CleanAndNormalised: return {cleanSilhouette(binary), normaliseSilhouette(binary)};
        case SilhouettePrep::Scaled: return {normaliseSilhouette(binary, 0.2, 4, false)};
    }
    return {binary};
}

namespace {
// [0, 1) from the generator's top 53 bits (the same on every standard library, unlike <random>'s
// distributions).
double unit(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }
double within(std::mt19937_64& rng, double lo, double hi) { return lo + (hi - lo) * unit(rng); }
}  // namespace

cv::Mat damageSilhouette(const cv::Mat& binary, std::uint64_t seed, const SilhouetteDamage& d) {
    std::mt19937_64 rng(seed);
    cv::Mat mask = binary != 0;
    const cv::Moments m = cv::moments(mask, true);
    if (m.m00 < 1) return mask;
    // Another rotation and scale of the hand in its ROI, about its centroid.
    const cv::Point2f centre(static_cast<float>(m.m10 / m.m00), static_cast<float>(m.m01 / m.m00));
    const cv::Mat M = cv::getRotationMatrix2D(centre, within(rng, -d.max_rotation_deg, d.max_rotation_deg),
                                              within(rng, 1.0 - d.max_scale, 1.0 + d.max_scale));
    cv::Mat turned;
    cv::warpAffine(mask, turned, M, mask.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0);
    mask = turned >= 128;
    // Holes where the skin rule missed a patch inside the hand (centred well inside it).
    cv::Mat inner;
    cv::erode(mask, inner, cv::getStructuringElement(cv::MORPH_ELLIPSE, {7, 7}));
    std::vector<cv::Point> inside;
    cv::findNonZero(inner, inside);
    const int holes = inside.empty() ? 0 : static_cast<int>(rng() % static_cast<std::uint64_t>(d.max_holes + 1));
    for (int h = 0; h < holes; ++h)
        cv::circle(mask, inside[rng() % inside.size()], 1 + static_cast<int>(rng() % 3), 0, cv::FILLED);
    // Ragged edges: pixels on either side of the outline flipped at random.
    cv::Mat grown, shrunk;
    cv::dilate(mask, grown, cv::Mat());
    cv::erode(mask, shrunk, cv::Mat());
    const cv::Mat edge = grown != shrunk;
    for (int v = 0; v < mask.rows; ++v)
        for (int u = 0; u < mask.cols; ++u) {
            std::uint8_t& px = mask.at<std::uint8_t>(v, u);
            const bool on_edge = edge.at<std::uint8_t>(v, u) != 0;
            const double flip = on_edge ? d.edge_flip : (px ? d.speckle_in : d.speckle_out);
            if (unit(rng) < flip) px = px ? 0 : 255;
        }
    return mask;
}

}  // namespace grasp::handpose
