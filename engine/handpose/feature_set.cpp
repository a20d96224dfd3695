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
    return n + "_" + borderName(border);
}

std::vector<float> FeatureSet::compute(const cv::Mat& binary) const {
    if (widths.empty()) throw InputError("feature set: the list of widths is empty");
    std::vector<float> v;
    v.reserve(static_cast<std::size_t>(dims()));
    for (const int r : widths) {
        for (const std::uint64_t c : hlac25Counts(binary, HlacOptions{r, border})) v.push_back(static_cast<float>(c));
    }
    return v;
}

FeatureSet parseFeatureSet(const std::string& name) {
    const std::string prefix = "hlac25_r";
    const std::size_t last = name.rfind('_');
    if (name.rfind(prefix, 0) != 0 || last == std::string::npos || last < prefix.size()) {
        throw InputError("feature set '" + name + "' is not of the form hlac25_r<w1>-<w2>..._<valid|pad>");
    }
    std::string widths = name.substr(prefix.size(), last - prefix.size());
    for (char& c : widths) c = c == '-' ? ',' : c;
    FeatureSet set;
    set.widths = parseWidthList(widths);
    set.border = parseBorder(name.substr(last + 1));
    return set;
}

}  // namespace grasp::handpose
