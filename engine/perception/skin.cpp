#include "perception/skin.h"

#include <algorithm>
#include <cmath>

#include "core/errors.h"
#include "core/json_fields.h"

namespace grasp::perception {

bool SkinRule::valueSaturationHue(int mx, int mn, std::uint8_t g, std::uint8_t b) const {
    const double v = mx / 255.0;
    if (v < value_min || v > value_max) return false;
    const double s = double(mx - mn) / mx;
    if (s < saturation_min || s > saturation_max) return false;
    // Hue between red (0) and yellow (60) with R the largest: H = 60 (G - B) / (max - min).
    const double h = 60.0 * (int(g) - int(b)) / double(mx - mn);
    return h >= hue_min_deg && h <= hue_max_deg;
}

namespace {

// The interval of x in [lo, hi] where the monotone test `pass` holds, as [first, last]; empty
// (first > last) where it holds nowhere. Throws where the passing values are not one interval,
// which monotone bounds rule out.
template <class Pass>
std::pair<int, int> passingInterval(int lo, int hi, Pass pass) {
    int first = hi + 1, last = lo - 1;
    for (int x = lo; x <= hi; ++x)
        if (pass(x)) {
            if (first <= hi && last != x - 1) throw InputError("skin rule: the bounds do not give one interval");
            first = std::min(first, x), last = x;
        }
    return {first, last};
}

}  // namespace

SkinLookup::SkinLookup(const SkinRule& rule) {
    // The integer tests of SkinRule::operator() come first there: a colour with max == min, or a
    // chroma under the minimum, never reaches the value, saturation and hue tests.
    for (int mx = 0; mx < 256; ++mx) {
        const double v = mx / 255.0;
        value_ok_[mx] = mx > 0 && v >= rule.value_min && v <= rule.value_max;
        const auto [lo, hi] = passingInterval(1, mx, [&](int chroma) {
            const double s = double(chroma) / mx;
            return chroma >= rule.chroma_min && s >= rule.saturation_min && s <= rule.saturation_max;
        });
        chroma_lo_[mx] = static_cast<std::int16_t>(lo), chroma_hi_[mx] = static_cast<std::int16_t>(hi);
    }
    hue_lo_[0] = 1, hue_hi_[0] = 0;  // chroma 0 has no hue
    for (int chroma = 1; chroma < 256; ++chroma) {
        const auto [lo, hi] = passingInterval(-chroma, chroma, [&](int hue_step) {
            const double h = 60.0 * hue_step / double(chroma);
            return h >= rule.hue_min_deg && h <= rule.hue_max_deg;
        });
        hue_lo_[chroma] = static_cast<std::int16_t>(lo), hue_hi_[chroma] = static_cast<std::int16_t>(hi);
    }
}

cv::Mat skinMask(const cv::Mat& bgr, const SkinRule& rule) {
    if (bgr.type() != CV_8UC3) throw InputError("skin mask: the colour image must be 8-bit BGR");
    cv::Mat mask(bgr.size(), CV_8UC1);
    for (int v = 0; v < bgr.rows; ++v) {
        const auto* in = bgr.ptr<cv::Vec3b>(v);
        auto* out = mask.ptr<std::uint8_t>(v);
        for (int u = 0; u < bgr.cols; ++u) out[u] = rule(in[u][0], in[u][1], in[u][2]) ? 255 : 0;
    }
    return mask;
}

int SkinColourModel::bin(std::uint8_t b, std::uint8_t g, std::uint8_t r) {
    // ITU-R BT.601 chroma, as OpenCV's COLOR_BGR2YCrCb.
    const double y = 0.299 * r + 0.587 * g + 0.114 * b;
    const double cr = std::clamp((r - y) * 0.713 + 128.0, 0.0, 255.0);
    const double cb = std::clamp((b - y) * 0.564 + 128.0, 0.0, 255.0);
    const int i = std::min(kBins - 1, int(cr) * kBins / 256), j = std::min(kBins - 1, int(cb) * kBins / 256);
    return i * kBins + j;
}

void SkinColourModel::addSamples(const cv::Mat& bgr, const cv::Mat& skin_mask) {
    if (bgr.type() != CV_8UC3 || skin_mask.type() != CV_8UC1 || bgr.size() != skin_mask.size())
        throw InputError("skin model: samples need an 8-bit BGR image and an 8-bit mask of the same size");
    for (int v = 0; v < bgr.rows; ++v)
        for (int u = 0; u < bgr.cols; ++u) {
            const cv::Vec3b c = bgr.at<cv::Vec3b>(v, u);
            if (skin_mask.at<std::uint8_t>(v, u)) {
                skin_[bin(c[0], c[1], c[2])] += 1;
                skin_total_ += 1;
            } else {
                other_[bin(c[0], c[1], c[2])] += 1;
                other_total_ += 1;
            }
        }
}

double SkinColourModel::skinProbability(std::uint8_t b, std::uint8_t g, std::uint8_t r) const {
    if (!trained()) return 0.5;
    const int k = bin(b, g, r);
    const double n = kBins * kBins;
    const double ps = (skin_[k] + 1.0) / (skin_total_ + n), po = (other_[k] + 1.0) / (other_total_ + n);
    const double prior = skin_total_ / (skin_total_ + other_total_);
    return ps * prior / (ps * prior + po * (1.0 - prior));
}

nlohmann::json SkinColourModel::toJson() const {
    return {{"format", "grasp-studio-skin-model"},
            {"version", 1},
            {"bins", kBins},
            {"threshold", threshold},
            {"skin", skin_},
            {"other", other_}};
}

SkinColourModel SkinColourModel::fromJson(const nlohmann::json& doc, const std::string& file) {
    const JsonReader r(doc, file);
    r.expectFormat("grasp-studio-skin-model", 1);
    if (r.integer("bins") != kBins) r.fail("bins", "must be " + std::to_string(kBins));
    SkinColourModel m;
    m.threshold = r.number("threshold");
    if (!(m.threshold > 0 && m.threshold < 1)) r.fail("threshold", "must lie in (0, 1)");
    for (const char* key : {"skin", "other"}) {
        const auto& a = r.field(key);
        if (!a.is_array() || a.size() != size_t(kBins * kBins)) r.fail(key, "must be an array of bins*bins counts");
        auto& dst = std::string(key) == "skin" ? m.skin_ : m.other_;
        double& total = std::string(key) == "skin" ? m.skin_total_ : m.other_total_;
        for (size_t i = 0; i < a.size(); ++i) {
            if (!a[i].is_number() || a[i].get<double>() < 0) r.fail(key, "counts must be non-negative numbers");
            dst[i] = a[i].get<double>();
            total += dst[i];
        }
    }
    return m;
}

}  // namespace grasp::perception
