// grasp-studio hlac IMAGE... : the raw HLAC counts of binary images, one CSV line per image after a
// header line (format in README.md, "Hand-pose database").
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "db/csv.h"
#include "handpose/feature_set.h"
#include "handpose/hlac.h"

namespace grasp::cli {
namespace {

int runHlac(const std::vector<std::string>& images, const std::string& widths_text, const std::string& border_text,
            bool header) {
    handpose::FeatureSet set;
    set.widths = handpose::parseWidthList(widths_text);
    set.border = handpose::parseBorder(border_text);
    // Every image is read and counted before anything is printed: a bad file gives no partial table.
    std::vector<std::vector<float>> rows;
    rows.reserve(images.size());
    for (const auto& path : images) rows.push_back(set.compute(handpose::loadBinaryImage(path)));

    if (header) {
        std::string line = "image";
        for (const int r : set.widths) {
            for (int m = 1; m <= handpose::kHlac25Size; ++m) {
                line += set.widths.size() == 1 ? ",m" + std::to_string(m)
                                               : ",r" + std::to_string(r) + "_m" + std::to_string(m);
            }
        }
        std::printf("%s\n", line.c_str());
    }
    for (std::size_t i = 0; i < images.size(); ++i) {
        std::string line = db::csvField(images[i]);
        for (const float v : rows[i]) line += "," + std::to_string(static_cast<unsigned long long>(v));
        std::printf("%s\n", line.c_str());
    }
    return 0;
}

}  // namespace

CommandFamily addHlacCommand(CLI::App& app) {
    struct Options {
        std::vector<std::string> images;
        std::string widths = "1", border = "valid";
        bool no_header = false;
    };
    auto o = std::make_shared<Options>();
    auto* hlac = app.add_subcommand(
        "hlac", "print the 25 raw HLAC counts of binary images (PNG/PGM, 0 = background), one CSV line per image");
    hlac->add_option("IMAGE", o->images, "binary image files")->required();
    hlac->add_option("--width", o->widths,
                     "displacement width r in pixels, or a list like 1,2,3 whose counts are concatenated (default 1)");
    hlac->add_option("--border", o->border,
                     "valid: reference pixels at least r from the border (default); pad: every pixel, outside = 0")
        ->check(CLI::IsMember({"valid", "pad"}));
    hlac->add_flag("--no-header", o->no_header, "omit the header line");
    return {[=] { return hlac->parsed(); }, [=] { return runHlac(o->images, o->widths, o->border, !o->no_header); }};
}

}  // namespace grasp::cli
