#include "handpose/feature_set.h"

#include <cctype>

#include "core/errors.h"

namespace grasp::handpose {

std::string borderName(HlacBorder border) { return border == HlacBorder::Valid ? "valid" : "pad"; }

HlacBorder parseBorder(const std::string& text) {
    if (text == "valid") return HlacBorder::Valid;
    if (text == "pad" || text == "zero" || text == "zeropad") return HlacBorder::ZeroPad;
    throw InputError("border '" + text + "' is not one of valid, pad");
}

std::vector<int> parseWidthList(const std::string& text) {
    std::vector<int> widths;
    std::size_t start = 0;
    while (start <= text.size()) {
        const std::size_t end = std::min(text.find(',', start), text.size());
        const std::string item = text.substr(start, end - start);
        bool digits = !item.empty() && item.size() <= 4;
        for (const char c : item) digits = digits && std::isdigit(static_cast<unsigned char>(c));
        if (!digits || std::stoi(item) < 1) {
            throw InputError("width list '" + text + "': '" + item + "' is not an integer >= 1");
        }
        widths.push_back(std::stoi(item));
        start = end + 1;
    }
    return widths;
}

std::string FeatureSet::name() const {
    std::string n = "hlac25_r";
    for (std::size_t i = 0; i < widths.size(); ++i) n += (i ? "-" : "") + std::to_string(widths[i]);
    n += "_" + borderName(border);
    return prep == SilhouettePrep::None ? n : n + "_" + prepName(prep);
}

std::vector<float> FeatureSet::compute(const cv::Mat& binary) const {
    if (widths.empty()) throw InputError("feature set: the list of widths is empty");
    std::vector<float> v;
    v.reserve(static_cast<std::size_t>(dims()));
    for (const cv::Mat& prepared : prepareSilhouette(binary, prep))
        for (const int r : widths) {
            for (const std::uint64_t c : hlac25Counts(prepared, HlacOptions{r, border}))
                v.push_back(static_cast<float>(c));
        }
    return v;
}

FeatureSet parseFeatureSet(const std::string& full_name) {
    const std::string prefix = "hlac25_r";
    std::string name = full_name;
    SilhouettePrep prep = SilhouettePrep::None;
    for (SilhouettePrep p : {SilhouettePrep::Clean, SilhouettePrep::Normalised, SilhouettePrep::CleanAndNormalised,
                             SilhouettePrep::Scaled}) {
        const std::string suffix = "_" + prepName(p);
        if (name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
            prep = p;
            name.resize(name.size() - suffix.size());
        }
    }
    const std::size_t last = name.rfind('_');
    if (name.rfind(prefix, 0) != 0 || last == std::string::npos || last < prefix.size()) {
        throw InputError("feature set '" + full_name +
                         "' is not of the form hlac25_r<w1>-<w2>..._<valid|pad>[_clean|_norm|_both|_scale]");
    }
    std::string widths = name.substr(prefix.size(), last - prefix.size());
    for (char& c : widths) c = c == '-' ? ',' : c;
    FeatureSet set;
    set.widths = parseWidthList(widths);
    set.border = parseBorder(name.substr(last + 1));
    set.prep = prep;
    return set;
}

}  // namespace grasp::handpose
