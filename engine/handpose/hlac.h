// Higher-order local autocorrelation (HLAC) features of binary hand silhouettes.
// The definition, the mask order and the border rules are those of shared/docs/hlac.md; the reference
// tables in shared/data/stes-gestures/ follow it exactly and the tests check this code against them.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

namespace grasp::handpose {

/// Number of binary HLAC patterns (orders 0, 1, 2 in a 3x3 neighbourhood, translation duplicates removed).
inline constexpr int kHlac25Size = 25;

/// The 25 binary masks in the standard order (hlac.md section 1.3); element i is mask m(i+1).
/// Each string is the 3x3 cell pattern read row by row from the top-left, '1' = pixel used; the centre
/// (5th character) is always used. Rows point down (image raster order). With displacement width r the
/// same pattern is stretched so that neighbours lie r pixels away.
/// This is the only place the mask order is written down; everything else is derived from it.
inline constexpr std::array<std::string_view, kHlac25Size> kHlac25Masks = {
    "000010000",  //  1 order 0: area (foreground pixel count)
    "000011000",  //  2 order 1: E, horizontal pair
    "001010000",  //  3 order 1: NE, diagonal pair /
    "010010000",  //  4 order 1: N, vertical pair
    "100010000",  //  5 order 1: NW, diagonal pair (NW-SE)
    "000111000",  //  6 order 2: W+E, straight line horizontal
    "001010100",  //  7 order 2: SW+NE, straight line /
    "010010010",  //  8 order 2: N+S, straight line vertical
    "100010001",  //  9 order 2: NW+SE, straight line (NW-SE)
    "001110000",  // 10 order 2: W+NE, 135 degree bend
    "010010100",  // 11 order 2: N+SW, 135 degree bend
    "100010010",  // 12 order 2: NW+S, 135 degree bend
    "000110001",  // 13 order 2: W+SE, 135 degree bend
    "000011100",  // 14 order 2: E+SW, 135 degree bend
    "001010010",  // 15 order 2: NE+S, 135 degree bend
    "010010001",  // 16 order 2: N+SE, 135 degree bend
    "100011000",  // 17 order 2: NW+E, 135 degree bend
    "010110000",  // 18 order 2: N+W, right-angle corner, orthogonal arms
    "100010100",  // 19 order 2: NW+SW, right-angle corner, diagonal arms
    "000110010",  // 20 order 2: W+S, right-angle corner, orthogonal arms
    "000010101",  // 21 order 2: SW+SE, right-angle corner, diagonal arms
    "000011010",  // 22 order 2: E+S, right-angle corner, orthogonal arms
    "001010001",  // 23 order 2: NE+SE, right-angle corner, diagonal arms
    "010011000",  // 24 order 2: N+E, right-angle corner, orthogonal arms
    "101010000",  // 25 order 2: NW+NE, right-angle corner, diagonal arms
};

/// Which pixels serve as reference pixels (hlac.md section 1.5, "Border handling").
enum class HlacBorder {
    /// Only pixels whose whole (2r+1)x(2r+1) window lies inside the image (rows and columns r..size-1-r);
    /// the convention of the public implementations and of the reference tables' "valid" columns.
    Valid,
    /// Every pixel is a reference pixel and pixels outside the image count as background.
    ZeroPad,
};

/// Options of hlac25Counts().
struct HlacOptions {
    /// Displacement width r in pixels (>= 1): neighbours are r pixels away, the window is (2r+1)^2.
    /// Default 1, the classic 3x3 HLAC.
    int width = 1;
    /// Border rule. Default Valid. Both rules agree when the foreground stays r pixels off the border.
    HlacBorder border = HlacBorder::Valid;
};

/// How hlacFeatures() scales the counts (hlac.md section 1.5, "Normalisation"). Per-dimension z-scoring
/// is not here on purpose: it needs the statistics of a database, not of one image.
enum class HlacNormalisation {
    /// The raw counts, unitless (the default of all public code and of the reference tables).
    Raw,
    /// Each count divided by the number of pixels of the image (rows * cols), so that images of
    /// different sizes are comparable; equivalent to Raw for a fixed crop size.
    PerPixel,
    /// Each width's 25 counts divided by that width's count m1 (the foreground area seen by that width),
    /// a rough scale normalisation; m1 of every block becomes 1. A block with m1 = 0 stays all zeros.
    PerArea,
    /// The whole concatenated vector scaled to unit Euclidean length; an all-zero vector stays zero.
    L2,
};

/// The 25 raw HLAC counts of a binary image: element i is the number of reference pixels where mask
/// kHlac25Masks[i], stretched to width options.width, lies entirely on foreground.
/// `binary` is CV_8UC1 with nonzero = foreground (any nonzero value; rows point down). It may be a view
/// (non-continuous ROI). An image with no foreground, or a Valid image smaller than 2r+1 in either
/// direction, gives all zeros.
/// Throws grasp::InputError when the image is empty or not CV_8UC1, or when options.width < 1.
std::array<std::uint64_t, kHlac25Size> hlac25Counts(const cv::Mat& binary, const HlacOptions& options = {});

/// The feature vector used for recognition: the 25 counts for each entry of `widths` (in that order,
/// 25 * widths.size() values), normalised as `normalisation` says.
/// Throws grasp::InputError as hlac25Counts() does, and when `widths` is empty.
std::vector<double> hlacFeatures(const cv::Mat& binary, const std::vector<int>& widths,
                                 HlacBorder border = HlacBorder::Valid,
                                 HlacNormalisation normalisation = HlacNormalisation::Raw);

/// Reads a binary silhouette (PGM, PNG, anything cv::imread reads as 8-bit single channel).
/// Returns CV_8UC1 with 0 = background and 255 = foreground, whatever nonzero value the file used.
/// Throws grasp::InputError naming the file when it cannot be read, when it is not 8-bit, when it
/// holds more than one nonzero value (the message gives the offending value), or when it is a colour
/// image (turning colour into a silhouette needs skin filtering, which is not available here yet).
cv::Mat loadBinaryImage(const std::string& path);

}  // namespace grasp::handpose
