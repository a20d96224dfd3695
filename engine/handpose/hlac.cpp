#include "handpose/hlac.h"

#include <cmath>
#include <filesystem>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/errors.h"

namespace grasp::handpose {
namespace {

constexpr int kCodeCount = 512;  // 2^9 neighbourhood codes
constexpr int kCentreBit = 4;    // cell 4 of the 3x3 string is the reference pixel itself

// Bit i of a neighbourhood code (and of a mask) is cell i of the 3x3 string, read row by row from the
// top-left, so the codes and kHlac25Masks share one layout.
constexpr std::uint32_t maskBits(std::string_view cells) {
    std::uint32_t bits = 0;
    for (std::size_t i = 0; i < cells.size(); ++i) {
        if (cells[i] == '1') bits |= 1u << i;
    }
    return bits;
}

// The 512x25 0/1 table of hlac.md's tip, one packed word per code: bit m of kContained[code] is set
// when every cell of mask m is foreground in `code`. Then count(m) = sum of hist[code] over those codes.
constexpr std::array<std::uint32_t, kCodeCount> buildContainedTable() {
    std::array<std::uint32_t, kCodeCount> table{};
    for (int code = 0; code < kCodeCount; ++code) {
        std::uint32_t contained = 0;
        for (int m = 0; m < kHlac25Size; ++m) {
            const std::uint32_t bits = maskBits(kHlac25Masks[static_cast<std::size_t>(m)]);
            if ((static_cast<std::uint32_t>(code) & bits) == bits) contained |= 1u << m;
        }
        table[static_cast<std::size_t>(code)] = contained;
    }
    return table;
}
constexpr std::array<std::uint32_t, kCodeCount> kContained = buildContainedTable();

// Compile-time guards on the table: every mask is 9 cells and uses the centre (else "count of
// positions where the pattern fits" would not be anchored at the reference pixel).
constexpr bool masksWellFormed() {
    for (const std::string_view cells : kHlac25Masks) {
        if (cells.size() != 9 || cells[kCentreBit] != '1') return false;
    }
    return true;
}
static_assert(masksWellFormed(), "each HLAC mask is a 9-cell string that uses the centre");
static_assert(kContained[kCodeCount - 1] == (1u << kHlac25Size) - 1, "a full window contains every mask");

// Histogram of the 9-bit codes of the reference pixels (rows and columns r..size-1-r of `img`).
// Pixels whose centre is background are skipped: every mask uses the centre, so their codes never
// contribute, and on silhouettes most pixels are background.
void histogramCodes(const cv::Mat& img, int r, std::array<std::uint64_t, kCodeCount>& hist) {
    for (int y = r; y < img.rows - r; ++y) {
        const std::uint8_t* up = img.ptr<std::uint8_t>(y - r);
        const std::uint8_t* mid = img.ptr<std::uint8_t>(y);
        const std::uint8_t* down = img.ptr<std::uint8_t>(y + r);
        for (int x = r; x < img.cols - r; ++x) {
            if (mid[x] == 0) continue;
            const unsigned code = (up[x - r] != 0) << 0 | (up[x] != 0) << 1 | (up[x + r] != 0) << 2 |
                                  (mid[x - r] != 0) << 3 | 1u << kCentreBit | (mid[x + r] != 0) << 5 |
                                  (down[x - r] != 0) << 6 | (down[x] != 0) << 7 | (down[x + r] != 0) << 8;
            ++hist[code];
        }
    }
}

}  // namespace

std::array<std::uint64_t, kHlac25Size> hlac25Counts(const cv::Mat& binary, const HlacOptions& options) {
    if (binary.empty()) throw InputError("hlac25Counts: the image is empty");
    if (binary.type() != CV_8UC1) {
        throw InputError("hlac25Counts: expected a CV_8UC1 binary image, got type " +
                         cv::typeToString(binary.type()));
    }
    const int r = options.width;
    if (r < 1) throw InputError("hlac25Counts: width must be >= 1 pixel, got " + std::to_string(r));

    std::array<std::uint64_t, kCodeCount> hist{};
    if (options.border == HlacBorder::ZeroPad) {
        // An r-pixel background margin makes every original pixel a "valid" reference pixel.
        // BORDER_ISOLATED: without it, a ROI view would be padded with its parent's pixels, not zeros.
        cv::Mat padded;
        cv::copyMakeBorder(binary, padded, r, r, r, r, cv::BORDER_CONSTANT | cv::BORDER_ISOLATED, cv::Scalar(0));
        histogramCodes(padded, r, hist);
    } else {
        histogramCodes(binary, r, hist);  // an image smaller than 2r+1 has no reference pixel: zeros
    }

    std::array<std::uint64_t, kHlac25Size> counts{};
    for (int code = 1 << kCentreBit; code < kCodeCount; ++code) {
        const std::uint64_t n = hist[static_cast<std::size_t>(code)];
        if (n == 0) continue;  // a silhouette uses few of the 256 codes
        const std::uint32_t contained = kContained[static_cast<std::size_t>(code)];
        for (int m = 0; m < kHlac25Size; ++m) {
            if (contained & (1u << m)) counts[static_cast<std::size_t>(m)] += n;
        }
    }
    return counts;
}

std::vector<double> hlacFeatures(const cv::Mat& binary, const std::vector<int>& widths, HlacBorder border,
                                 HlacNormalisation normalisation) {
    if (widths.empty()) throw InputError("hlacFeatures: the list of widths is empty");

    std::vector<double> features;
    features.reserve(widths.size() * kHlac25Size);
    for (const int width : widths) {
        const auto counts = hlac25Counts(binary, HlacOptions{width, border});
        // m1 of this width: the blocks of different widths see slightly different areas under Valid.
        const double area = static_cast<double>(counts[0]);
        for (const std::uint64_t c : counts) {
            double value = static_cast<double>(c);
            if (normalisation == HlacNormalisation::PerArea) value = area > 0 ? value / area : 0.0;
            features.push_back(value);
        }
    }

    if (normalisation == HlacNormalisation::PerPixel) {
        const double pixels = static_cast<double>(binary.total());
        for (double& f : features) f /= pixels;
    } else if (normalisation == HlacNormalisation::L2) {
        double sum_sq = 0.0;
        for (const double f : features) sum_sq += f * f;
        if (sum_sq > 0.0) {
            const double inv_norm = 1.0 / std::sqrt(sum_sq);
            for (double& f : features) f *= inv_norm;
        }
    }
    return features;
}

cv::Mat loadBinaryImage(const std::string& path) {
    // Checked first so a missing file gives our message rather than OpenCV's warning on stderr.
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path + ": no such image file");
    const cv::Mat image = cv::imread(path, cv::IMREAD_UNCHANGED);
    if (image.empty()) throw InputError(path + ": cannot be read as an image (unknown or corrupt format)");
    if (image.channels() >= 3) {
        throw InputError(path + ": is a colour image (" + std::to_string(image.channels()) +
                         " channels); turning colour into a hand silhouette needs skin filtering, "
                         "which is not available here yet. Give a binary mask (0 = background).");
    }
    if (image.channels() != 1) {
        throw InputError(path + ": expected a single-channel image, got " + std::to_string(image.channels()) +
                         " channels");
    }
    if (image.depth() != CV_8U) {
        throw InputError(path + ": expected an 8-bit binary image, got type " + cv::typeToString(image.type()));
    }

    // Binary means 0 and at most one other value; report the first pixel that breaks that.
    int foreground = 0;
    for (int y = 0; y < image.rows; ++y) {
        const std::uint8_t* row = image.ptr<std::uint8_t>(y);
        for (int x = 0; x < image.cols; ++x) {
            const int v = row[x];
            if (v == 0 || v == foreground) continue;
            if (foreground == 0) {
                foreground = v;
                continue;
            }
            throw InputError(path + ": not a binary image: pixel (x " + std::to_string(x) + ", y " +
                             std::to_string(y) + ") has value " + std::to_string(v) +
                             " but the foreground value is " + std::to_string(foreground) +
                             " (expected only 0 and one other value)");
        }
    }
    cv::Mat binary;
    cv::compare(image, 0, binary, cv::CMP_NE);  // 0 / 255
    return binary;
}

}  // namespace grasp::handpose
