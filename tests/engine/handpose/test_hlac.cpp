// HLAC counts against independent truth: the stes-gestures reference tables (checked against a public
// numpy implementation), the hand-checkable synthetic images, closed-form counts of filled squares, a
// brute-force mask-by-mask count, and the additivity / shift invariance the definition promises.
#include "handpose/hlac.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/errors.h"

namespace grasp::handpose {
namespace {

namespace fs = std::filesystem;
using Counts = std::array<std::uint64_t, kHlac25Size>;

// The shared data folder: $GRASP_SHARED_DATA if set, else the build's GRASP_SHARED_DATA_DIR.
// (A path relative to the working directory is not used: ctest and IDEs run tests from different places.)
std::optional<fs::path> sharedDataDir() {
    if (const char* env = std::getenv("GRASP_SHARED_DATA"); env != nullptr && *env != '\0') return fs::path(env);
#ifdef GRASP_SHARED_DATA_DIR
    return fs::path(GRASP_SHARED_DATA_DIR);
#else
    return std::nullopt;
#endif
}

// The stes-gestures folder, or the reason it is not usable (for GTEST_SKIP).
std::optional<fs::path> stesDir(std::string& why_not) {
    const auto base = sharedDataDir();
    if (!base) {
        why_not = "no shared data path: set GRASP_SHARED_DATA or build with GRASP_SHARED_DATA_DIR";
        return std::nullopt;
    }
    const fs::path dir = *base / "stes-gestures";
    if (!fs::exists(dir / "labels.csv")) {
        why_not = "reference data not found: " + (dir / "labels.csv").string() +
                  " is missing (set GRASP_SHARED_DATA to the shared/data folder)";
        return std::nullopt;
    }
    return dir;
}

std::vector<std::string> splitCsvLine(const std::string& line) {
    std::vector<std::string> fields;
    std::stringstream ss(line);
    std::string field;
    while (std::getline(ss, field, ',')) fields.push_back(field);
    if (!line.empty() && line.back() == ',') fields.emplace_back();
    return fields;
}

// A CSV file as a header and rows of fields; fails the test when it cannot be opened.
struct Csv {
    std::vector<std::string> header;
    std::vector<std::vector<std::string>> rows;

    int column(const std::string& name) const {
        const auto it = std::find(header.begin(), header.end(), name);
        return it == header.end() ? -1 : static_cast<int>(it - header.begin());
    }
};

Csv readCsv(const fs::path& path) {
    Csv csv;
    std::ifstream in(path);
    EXPECT_TRUE(in.good()) << "cannot open " << path;
    std::string line;
    bool first = true;
    while (std::getline(in, line)) {
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.empty()) continue;
        if (first) {
            csv.header = splitCsvLine(line);
            first = false;
        } else {
            csv.rows.push_back(splitCsvLine(line));
        }
    }
    return csv;
}

// Columns m1..m25 of a row, located by name.
Counts countsFromRow(const Csv& csv, const std::vector<std::string>& row) {
    Counts counts{};
    for (int m = 0; m < kHlac25Size; ++m) {
        const int col = csv.column("m" + std::to_string(m + 1));
        counts[static_cast<std::size_t>(m)] = std::stoull(row.at(static_cast<std::size_t>(col)));
    }
    return counts;
}

std::string describeMask(int m) {
    return "m" + std::to_string(m + 1) + " (3x3 " + std::string(kHlac25Masks[static_cast<std::size_t>(m)]) + ")";
}

// First differing mask, or -1.
int firstDifference(const Counts& a, const Counts& b) {
    for (int m = 0; m < kHlac25Size; ++m) {
        if (a[static_cast<std::size_t>(m)] != b[static_cast<std::size_t>(m)]) return m;
    }
    return -1;
}

Counts sum(const Counts& a, const Counts& b) {
    Counts s{};
    for (std::size_t m = 0; m < s.size(); ++m) s[m] = a[m] + b[m];
    return s;
}

// Straight from the definition, independent of the code histogram: for every reference pixel and every
// mask, test each used cell, pixels outside the image being background.
Counts bruteForceCounts(const cv::Mat& img, int r, HlacBorder border) {
    Counts counts{};
    const int lo = border == HlacBorder::Valid ? r : 0;
    const auto fg = [&](int y, int x) {
        return y >= 0 && y < img.rows && x >= 0 && x < img.cols && img.at<std::uint8_t>(y, x) != 0;
    };
    for (int y = lo; y < img.rows - lo; ++y) {
        for (int x = lo; x < img.cols - lo; ++x) {
            for (int m = 0; m < kHlac25Size; ++m) {
                bool fits = true;
                for (int cell = 0; cell < 9 && fits; ++cell) {
                    if (kHlac25Masks[static_cast<std::size_t>(m)][static_cast<std::size_t>(cell)] != '1') continue;
                    const int dy = (cell / 3 - 1) * r;
                    const int dx = (cell % 3 - 1) * r;
                    fits = fg(y + dy, x + dx);
                }
                if (fits) ++counts[static_cast<std::size_t>(m)];
            }
        }
    }
    return counts;
}

// The per-pixel implementation hlac25Counts() used before its bit-parallel rewrite, kept as a second
// reference: a histogram of the 9-bit neighbourhood codes of the foreground reference pixels, then
// count(m) = the number of reference pixels whose code contains mask m. ZeroPad pads with zeros first.
Counts codeHistogramCounts(const cv::Mat& binary, int r, HlacBorder border) {
    cv::Mat img = binary;
    if (border == HlacBorder::ZeroPad) {
        cv::copyMakeBorder(binary, img, r, r, r, r, cv::BORDER_CONSTANT | cv::BORDER_ISOLATED, cv::Scalar(0));
    }
    std::vector<std::uint64_t> hist(512, 0);
    for (int y = r; y < img.rows - r; ++y) {
        const std::uint8_t* up = img.ptr<std::uint8_t>(y - r);
        const std::uint8_t* mid = img.ptr<std::uint8_t>(y);
        const std::uint8_t* down = img.ptr<std::uint8_t>(y + r);
        for (int x = r; x < img.cols - r; ++x) {
            if (mid[x] == 0) continue;
            const unsigned code = (up[x - r] != 0) << 0 | (up[x] != 0) << 1 | (up[x + r] != 0) << 2 |
                                  (mid[x - r] != 0) << 3 | 1u << 4 | (mid[x + r] != 0) << 5 | (down[x - r] != 0) << 6 |
                                  (down[x] != 0) << 7 | (down[x + r] != 0) << 8;
            ++hist[code];
        }
    }
    Counts counts{};
    for (unsigned code = 0; code < 512; ++code) {
        if (hist[code] == 0) continue;
        for (int m = 0; m < kHlac25Size; ++m) {
            unsigned bits = 0;
            for (int i = 0; i < 9; ++i) {
                if (kHlac25Masks[static_cast<std::size_t>(m)][static_cast<std::size_t>(i)] == '1') bits |= 1u << i;
            }
            if ((code & bits) == bits) counts[static_cast<std::size_t>(m)] += hist[code];
        }
    }
    return counts;
}

cv::Mat randomBinary(int rows, int cols, double p, unsigned seed) {
    std::mt19937 rng(seed);
    std::bernoulli_distribution on(p);
    cv::Mat img(rows, cols, CV_8UC1);
    for (int y = 0; y < rows; ++y) {
        for (int x = 0; x < cols; ++x) img.at<std::uint8_t>(y, x) = on(rng) ? 255 : 0;
    }
    return img;
}

std::string tempPath(const std::string& name) {
    return (fs::path(::testing::TempDir()) / ("grasp_test_hlac_" + name)).string();
}

void writePgm(const std::string& path, int width, int height, const std::vector<std::uint8_t>& pixels) {
    std::ofstream out(path, std::ios::binary);
    out << "P5\n" << width << " " << height << "\n255\n";
    out.write(reinterpret_cast<const char*>(pixels.data()), static_cast<std::streamsize>(pixels.size()));
    ASSERT_TRUE(out.good()) << "cannot write " << path;
}

// ---------------------------------------------------------------------------------------------------
// Reference tables on the 700 real silhouettes.

struct ReferenceTable {
    const char* file;
    int width;
    HlacBorder border;
};

void PrintTo(const ReferenceTable& table, std::ostream* os) { *os << table.file; }

class StesReference : public ::testing::TestWithParam<ReferenceTable> {};

TEST_P(StesReference, MatchesEveryImageExactly) {
    std::string why_not;
    const auto dir = stesDir(why_not);
    if (!dir) GTEST_SKIP() << why_not;
    const ReferenceTable& table = GetParam();

    const Csv labels = readCsv(*dir / "labels.csv");
    const Csv reference = readCsv(*dir / table.file);
    const int label_index = labels.column("index");
    const int label_file = labels.column("pgm_file");
    const int ref_index = reference.column("index");
    ASSERT_GE(label_index, 0) << "labels.csv has no 'index' column";
    ASSERT_GE(label_file, 0) << "labels.csv has no 'pgm_file' column";
    ASSERT_GE(ref_index, 0) << table.file << " has no 'index' column";
    for (int m = 0; m < kHlac25Size; ++m) {
        ASSERT_GE(reference.column("m" + std::to_string(m + 1)), 0) << table.file << " lacks column m" << m + 1;
    }
    ASSERT_EQ(labels.rows.size(), 700u) << "labels.csv should list the 700 images of the developer subset";
    ASSERT_EQ(reference.rows.size(), labels.rows.size()) << table.file << " and labels.csv differ in length";

    std::map<std::string, Counts> expected_by_index;
    for (const auto& row : reference.rows) {
        expected_by_index[row.at(static_cast<std::size_t>(ref_index))] = countsFromRow(reference, row);
    }

    int mismatched_images = 0;
    std::string first_mismatch;
    for (const auto& row : labels.rows) {
        const std::string& index = row.at(static_cast<std::size_t>(label_index));
        const std::string& file = row.at(static_cast<std::size_t>(label_file));
        const auto it = expected_by_index.find(index);
        ASSERT_NE(it, expected_by_index.end()) << table.file << " has no row for image index " << index;

        const cv::Mat img = loadBinaryImage((*dir / file).string());
        ASSERT_EQ(img.rows, 64) << file;
        ASSERT_EQ(img.cols, 64) << file;
        const Counts got = hlac25Counts(img, HlacOptions{table.width, table.border});
        const int m = firstDifference(got, it->second);
        if (m < 0) continue;
        if (mismatched_images++ == 0) {
            first_mismatch = file + " (index " + index + "), mask " + describeMask(m) + ": reference " +
                             std::to_string(it->second[static_cast<std::size_t>(m)]) + ", computed " +
                             std::to_string(got[static_cast<std::size_t>(m)]);
        }
    }
    EXPECT_EQ(mismatched_images, 0) << mismatched_images << " of " << labels.rows.size() << " images differ from "
                                    << table.file << "; first: " << first_mismatch;
}

INSTANTIATE_TEST_SUITE_P(Hlac, StesReference,
                         ::testing::Values(ReferenceTable{"hlac25_valid_r1.csv", 1, HlacBorder::Valid},
                                           ReferenceTable{"hlac25_valid_r2.csv", 2, HlacBorder::Valid},
                                           ReferenceTable{"hlac25_valid_r3.csv", 3, HlacBorder::Valid},
                                           ReferenceTable{"hlac25_zeropad_r1.csv", 1, HlacBorder::ZeroPad}),
                         [](const ::testing::TestParamInfo<ReferenceTable>& info) {
                             std::string name = info.param.file;
                             name = name.substr(0, name.find('.'));
                             return name;
                         });

TEST(Hlac, SyntheticExpectedCounts) {
    std::string why_not;
    const auto dir = stesDir(why_not);
    if (!dir) GTEST_SKIP() << why_not;
    const fs::path synthetic = *dir / "synthetic";
    const Csv expected = readCsv(synthetic / "expected_hlac25.csv");
    const int col_image = expected.column("image");
    const int col_border = expected.column("border");
    const int col_r = expected.column("r");
    ASSERT_GE(col_image, 0);
    ASSERT_GE(col_border, 0);
    ASSERT_GE(col_r, 0);
    ASSERT_FALSE(expected.rows.empty());

    for (const auto& row : expected.rows) {
        const std::string image = row.at(static_cast<std::size_t>(col_image));
        const std::string border_name = row.at(static_cast<std::size_t>(col_border));
        ASSERT_TRUE(border_name == "valid" || border_name == "zero") << "unknown border " << border_name;
        const HlacBorder border = border_name == "valid" ? HlacBorder::Valid : HlacBorder::ZeroPad;
        const int r = std::stoi(row.at(static_cast<std::size_t>(col_r)));

        const cv::Mat img = loadBinaryImage((synthetic / (image + ".pgm")).string());
        const Counts want = countsFromRow(expected, row);
        const Counts got = hlac25Counts(img, HlacOptions{r, border});
        const int m = firstDifference(got, want);
        EXPECT_LT(m, 0) << image << " border " << border_name << " r " << r << ", mask "
                        << (m >= 0 ? describeMask(m) : "") << ": expected "
                        << (m >= 0 ? want[static_cast<std::size_t>(m)] : 0) << ", computed "
                        << (m >= 0 ? got[static_cast<std::size_t>(m)] : 0);
    }
}

// ---------------------------------------------------------------------------------------------------
// Analytic cases.

TEST(Hlac, EmptyImageGivesZeros) {
    const cv::Mat img = cv::Mat::zeros(20, 30, CV_8UC1);
    for (int r = 1; r <= 3; ++r) {
        for (const HlacBorder border : {HlacBorder::Valid, HlacBorder::ZeroPad}) {
            EXPECT_EQ(hlac25Counts(img, {r, border}), Counts{}) << "r " << r;
        }
    }
}

TEST(Hlac, SinglePixelIsAreaOne) {
    cv::Mat img = cv::Mat::zeros(11, 11, CV_8UC1);
    img.at<std::uint8_t>(5, 5) = 1;  // any nonzero value is foreground
    Counts want{};
    want[0] = 1;
    for (int r = 1; r <= 5; ++r) {
        EXPECT_EQ(hlac25Counts(img, {r, HlacBorder::Valid}), want) << "r " << r;
        EXPECT_EQ(hlac25Counts(img, {r, HlacBorder::ZeroPad}), want) << "r " << r;
    }
}

// A filled k x k square: a pattern fits wherever its bounding box does, so each count is a product of
// (k - horizontal extent) and (k - vertical extent), written out here by hand from the mask shapes.
Counts filledSquareCounts(std::uint64_t k, std::uint64_t r) {
    const std::uint64_t a = k - r;        // one step
    const std::uint64_t b = k - 2 * r;    // two steps
    return {k * k,                        // 1 area
            k * a, a * a, k * a, a * a,   // 2-5 pairs E, NE, N, NW
            k * b, b * b, k * b, b * b,   // 6-9 lines horizontal, /, vertical, NW-SE
            b * a, a * b, a * b, b * a,   // 10-13 bends (2 steps one way, 1 step the other)
            b * a, b * a, a * b, b * a,   // 14-17 bends
            a * a, a * b, a * a, b * a,   // 18-21 corners: orthogonal arms a*a, diagonal arms a*b
            a * a, a * b, a * a, b * a};  // 22-25 corners
}

TEST(Hlac, FilledSquareClosedFormR1) {
    for (int k = 2; k <= 10; ++k) {
        cv::Mat img = cv::Mat::zeros(k + 6, k + 6, CV_8UC1);
        img(cv::Rect(3, 3, k, k)).setTo(255);
        const Counts got = hlac25Counts(img);
        const auto ku = static_cast<std::uint64_t>(k);
        EXPECT_EQ(got[1], ku * (ku - 1)) << "horizontal pairs, k " << k;  // k(k-1)
        EXPECT_EQ(got[3], ku * (ku - 1)) << "vertical pairs, k " << k;
        EXPECT_EQ(got[2], (ku - 1) * (ku - 1)) << "diagonal pairs, k " << k;
        EXPECT_EQ(got[5], ku * (ku - 2)) << "horizontal lines, k " << k;
        EXPECT_EQ(got, filledSquareCounts(ku, 1)) << "k " << k;
    }
}

TEST(Hlac, FilledSquareClosedFormWiderMasks) {
    for (int r = 1; r <= 4; ++r) {
        for (int k = 2 * r; k <= 2 * r + 8; ++k) {
            const int margin = r + 2;
            cv::Mat img = cv::Mat::zeros(k + 2 * margin, k + 2 * margin + 3, CV_8UC1);
            img(cv::Rect(margin, margin, k, k)).setTo(255);
            const Counts want = filledSquareCounts(static_cast<std::uint64_t>(k), static_cast<std::uint64_t>(r));
            EXPECT_EQ(hlac25Counts(img, {r, HlacBorder::Valid}), want) << "k " << k << " r " << r;
            EXPECT_EQ(hlac25Counts(img, {r, HlacBorder::ZeroPad}), want) << "k " << k << " r " << r;
        }
    }
}

TEST(Hlac, AgreesWithBruteForce) {
    // Sizes include images smaller than the window (Valid gives zeros) and non-square ones.
    const std::vector<cv::Size> sizes = {{1, 1}, {2, 3}, {5, 5}, {7, 4}, {16, 16}, {33, 20}, {64, 64}};
    unsigned seed = 1;
    for (const cv::Size size : sizes) {
        for (const double p : {0.3, 0.6, 0.9}) {
            const cv::Mat img = randomBinary(size.height, size.width, p, seed++);
            for (int r = 1; r <= 4; ++r) {
                for (const HlacBorder border : {HlacBorder::Valid, HlacBorder::ZeroPad}) {
                    const Counts want = bruteForceCounts(img, r, border);
                    const Counts got = hlac25Counts(img, {r, border});
                    const int m = firstDifference(got, want);
                    ASSERT_LT(m, 0) << size << " p " << p << " r " << r << " border "
                                    << (border == HlacBorder::Valid ? "valid" : "zeropad") << " mask "
                                    << describeMask(m) << ": brute force " << want[static_cast<std::size_t>(m)]
                                    << ", computed " << got[static_cast<std::size_t>(m)];
                }
            }
        }
    }
}

// Random images of random sizes (narrower than the window, several 64-bit words wide, widths that are
// not multiples of 64), densities, widths r (up to past one word) and borders, many of them ROI views
// into a larger random image, against both references.
TEST(Hlac, AgreesWithReferencesOnRandomImagesAndViews) {
    std::mt19937 rng(2024);
    const auto uniform = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
    int cases = 0;
    for (int t = 0; t < 800; ++t) {
        const int size_class = t % 4;
        const int rows = size_class == 0 ? uniform(1, 9) : size_class == 3 ? uniform(60, 140) : uniform(1, 70);
        const int cols = size_class == 0 ? uniform(1, 9) : size_class == 3 ? uniform(60, 260) : uniform(1, 140);
        const double density = std::uniform_real_distribution<double>(0.0, 1.0)(rng);
        const bool view = t % 2 == 1;
        cv::Mat img = randomBinary(rows, cols, density, 7000u + static_cast<unsigned>(t));
        if (t % 3 == 2) img.setTo(cv::Scalar(uniform(1, 254)), img);  // any nonzero value is foreground
        if (view) {
            // Foreground all around the view: a padding bug would count it.
            const int left = uniform(1, 70), top = uniform(1, 5);
            cv::Mat parent = randomBinary(rows + top + uniform(1, 5), cols + left + uniform(1, 70), 0.7,
                                          9000u + static_cast<unsigned>(t));
            img.copyTo(parent(cv::Rect(left, top, cols, rows)));
            img = parent(cv::Rect(left, top, cols, rows));
        }
        const int r = t % 10 == 9 ? uniform(60, 140) : t % 5 == 4 ? uniform(5, 20) : uniform(1, 4);
        for (const HlacBorder border : {HlacBorder::Valid, HlacBorder::ZeroPad}) {
            const Counts got = hlac25Counts(img, {r, border});
            const Counts want = codeHistogramCounts(img.clone(), r, border);
            const int m = firstDifference(got, want);
            ASSERT_LT(m, 0) << rows << "x" << cols << (view ? " view" : "") << " density " << density << " r " << r
                            << (border == HlacBorder::Valid ? " valid" : " zeropad") << " mask " << describeMask(m)
                            << ": reference " << want[static_cast<std::size_t>(m)] << ", computed "
                            << got[static_cast<std::size_t>(m)];
            if (t % 6 == 1 && rows * cols <= 6000) {  // the slow reference on the smaller images
                ASSERT_EQ(got, bruteForceCounts(img, r, border)) << rows << "x" << cols << " r " << r;
            }
            ++cases;
        }
    }
    EXPECT_EQ(cases, 1600);
}

// Sizes past the implementation's inline buffers (many rows, more than 16 words per row).
TEST(Hlac, AgreesWithReferenceOnLargeImages) {
    const std::vector<cv::Size> sizes = {{70, 700}, {1100, 3}, {1100, 9}, {130, 257}};
    unsigned seed = 500;
    for (const cv::Size size : sizes) {
        const cv::Mat img = randomBinary(size.height, size.width, 0.55, seed++);
        for (const int r : {1, 2, 65}) {
            for (const HlacBorder border : {HlacBorder::Valid, HlacBorder::ZeroPad}) {
                EXPECT_EQ(hlac25Counts(img, {r, border}), codeHistogramCounts(img, r, border))
                    << size << " r " << r << (border == HlacBorder::Valid ? " valid" : " zeropad");
            }
        }
    }
}

TEST(Hlac, AdditiveOverSeparatedBlobs) {
    const cv::Mat blob_a = randomBinary(12, 12, 0.7, 7);
    const cv::Mat blob_b = randomBinary(10, 14, 0.5, 8);
    for (int r = 1; r <= 3; ++r) {
        // Blobs more than 2r apart never share a window; each sits r+1 away from the border.
        cv::Mat a = cv::Mat::zeros(40, 48, CV_8UC1);
        cv::Mat b = a.clone();
        blob_a.copyTo(a(cv::Rect(r + 1, r + 1, blob_a.cols, blob_a.rows)));
        blob_b.copyTo(b(cv::Rect(r + 1 + blob_a.cols + 2 * r + 1, 20, blob_b.cols, blob_b.rows)));
        cv::Mat both;
        cv::bitwise_or(a, b, both);
        for (const HlacBorder border : {HlacBorder::Valid, HlacBorder::ZeroPad}) {
            EXPECT_EQ(hlac25Counts(both, {r, border}), sum(hlac25Counts(a, {r, border}), hlac25Counts(b, {r, border})))
                << "r " << r;
        }
    }
}

TEST(Hlac, ShiftInvariantAwayFromBorder) {
    const cv::Mat blob = randomBinary(15, 11, 0.6, 42);
    for (int r = 1; r <= 3; ++r) {
        cv::Mat first = cv::Mat::zeros(50, 50, CV_8UC1);
        cv::Mat second = first.clone();
        blob.copyTo(first(cv::Rect(r, r, blob.cols, blob.rows)));  // the closest Valid allows
        blob.copyTo(second(cv::Rect(50 - r - blob.cols, 23, blob.cols, blob.rows)));
        const Counts reference = hlac25Counts(first, {r, HlacBorder::Valid});
        EXPECT_NE(reference, Counts{});
        EXPECT_EQ(hlac25Counts(second, {r, HlacBorder::Valid}), reference) << "r " << r;
        EXPECT_EQ(hlac25Counts(first, {r, HlacBorder::ZeroPad}), reference) << "r " << r;
        EXPECT_EQ(hlac25Counts(second, {r, HlacBorder::ZeroPad}), reference) << "r " << r;
    }
}

TEST(Hlac, BordersDifferWhenForegroundTouchesTheEdge) {
    const cv::Mat full(6, 9, CV_8UC1, cv::Scalar(255));
    EXPECT_EQ(hlac25Counts(full, {1, HlacBorder::ZeroPad})[0], 54u);    // every pixel
    EXPECT_EQ(hlac25Counts(full, {1, HlacBorder::Valid})[0], 4u * 7u);  // rows/cols 1..size-2
    EXPECT_EQ(hlac25Counts(full, {2, HlacBorder::Valid})[0], 2u * 5u);  // rows/cols 2..size-3
    EXPECT_EQ(hlac25Counts(full, {3, HlacBorder::Valid}), Counts{});    // 6 rows < 7: no reference pixel
}

TEST(Hlac, RoiViewEqualsItsCopy) {
    const cv::Mat big = randomBinary(40, 50, 0.6, 99);
    const cv::Mat view = big(cv::Rect(5, 7, 30, 25));
    ASSERT_FALSE(view.isContinuous());
    for (int r = 1; r <= 3; ++r) {
        for (const HlacBorder border : {HlacBorder::Valid, HlacBorder::ZeroPad}) {
            EXPECT_EQ(hlac25Counts(view, {r, border}), hlac25Counts(view.clone(), {r, border})) << "r " << r;
        }
    }
}

TEST(Hlac, RejectsBadInput) {
    EXPECT_THROW(hlac25Counts(cv::Mat()), InputError);
    EXPECT_THROW(hlac25Counts(cv::Mat::zeros(8, 8, CV_8UC3)), InputError);
    EXPECT_THROW(hlac25Counts(cv::Mat::zeros(8, 8, CV_16UC1)), InputError);
    EXPECT_THROW(hlac25Counts(cv::Mat::zeros(8, 8, CV_8UC1), {0, HlacBorder::Valid}), InputError);
    EXPECT_THROW(hlacFeatures(cv::Mat::zeros(8, 8, CV_8UC1), {}), InputError);
    EXPECT_THROW(hlacFeatures(cv::Mat::zeros(8, 8, CV_8UC1), {1, -2}), InputError);
}

// ---------------------------------------------------------------------------------------------------
// Feature vectors.

TEST(Hlac, FeaturesConcatenateWidthsAndNormalise) {
    cv::Mat img = cv::Mat::zeros(64, 48, CV_8UC1);
    cv::ellipse(img, cv::Point(24, 32), cv::Size(14, 22), 20.0, 0.0, 360.0, cv::Scalar(255), cv::FILLED);
    const std::vector<int> widths = {1, 2, 3};

    const std::vector<double> raw = hlacFeatures(img, widths, HlacBorder::Valid, HlacNormalisation::Raw);
    ASSERT_EQ(raw.size(), 75u);
    for (std::size_t w = 0; w < widths.size(); ++w) {
        const Counts counts = hlac25Counts(img, {widths[w], HlacBorder::Valid});
        for (std::size_t m = 0; m < counts.size(); ++m) {
            EXPECT_EQ(raw[w * 25 + m], static_cast<double>(counts[m])) << "width " << widths[w] << " m" << m + 1;
        }
    }

    const auto per_pixel = hlacFeatures(img, widths, HlacBorder::Valid, HlacNormalisation::PerPixel);
    const auto per_area = hlacFeatures(img, widths, HlacBorder::Valid, HlacNormalisation::PerArea);
    const auto l2 = hlacFeatures(img, widths, HlacBorder::Valid, HlacNormalisation::L2);
    ASSERT_EQ(per_pixel.size(), 75u);
    ASSERT_EQ(per_area.size(), 75u);
    ASSERT_EQ(l2.size(), 75u);
    double norm_sq = 0.0;
    for (std::size_t i = 0; i < raw.size(); ++i) {
        EXPECT_DOUBLE_EQ(per_pixel[i], raw[i] / (64.0 * 48.0));
        EXPECT_DOUBLE_EQ(per_area[i], raw[i] / raw[i / 25 * 25]);
        norm_sq += l2[i] * l2[i];
    }
    EXPECT_NEAR(std::sqrt(norm_sq), 1.0, 1e-12);
    EXPECT_DOUBLE_EQ(l2[3] / l2[0], raw[3] / raw[0]);  // L2 only scales

    // No foreground: every normalisation gives zeros rather than NaN.
    const cv::Mat empty = cv::Mat::zeros(16, 16, CV_8UC1);
    for (const auto n :
         {HlacNormalisation::Raw, HlacNormalisation::PerPixel, HlacNormalisation::PerArea, HlacNormalisation::L2}) {
        const auto f = hlacFeatures(empty, {1, 2}, HlacBorder::ZeroPad, n);
        ASSERT_EQ(f.size(), 50u);
        for (const double v : f) EXPECT_EQ(v, 0.0);
    }
}

// ---------------------------------------------------------------------------------------------------
// Loading.

TEST(Hlac, LoadBinaryImageNormalisesForeground) {
    const std::string path = tempPath("binary_0_1.pgm");
    // 4x3, foreground value 1 (a legal binary PGM even though it looks black in a viewer).
    writePgm(path, 4, 3, {0, 1, 1, 0, 0, 1, 0, 0, 1, 1, 1, 0});
    const cv::Mat img = loadBinaryImage(path);
    ASSERT_EQ(img.type(), CV_8UC1);
    ASSERT_EQ(img.size(), cv::Size(4, 3));
    EXPECT_EQ(img.at<std::uint8_t>(0, 0), 0);
    EXPECT_EQ(img.at<std::uint8_t>(0, 1), 255);
    EXPECT_EQ(cv::countNonZero(img), 6);
    fs::remove(path);
}

TEST(Hlac, LoadBinaryImageRejectsGreyLevels) {
    const std::string path = tempPath("three_levels.pgm");
    writePgm(path, 3, 2, {0, 255, 0, 128, 255, 0});
    try {
        loadBinaryImage(path);
        FAIL() << "a PGM with values 0, 128 and 255 was accepted as binary";
    } catch (const InputError& e) {
        const std::string message = e.what();
        EXPECT_NE(message.find("three_levels.pgm"), std::string::npos) << message;
        EXPECT_NE(message.find("128"), std::string::npos) << message;
    }
    fs::remove(path);
}

TEST(Hlac, LoadBinaryImageRejectsColourAndMissingFiles) {
    const std::string colour_path = tempPath("colour.png");
    cv::Mat colour(4, 4, CV_8UC3, cv::Scalar(10, 120, 200));
    ASSERT_TRUE(cv::imwrite(colour_path, colour));
    try {
        loadBinaryImage(colour_path);
        FAIL() << "a colour PNG was accepted";
    } catch (const InputError& e) {
        const std::string message = e.what();
        EXPECT_NE(message.find("colour.png"), std::string::npos) << message;
        EXPECT_NE(message.find("skin"), std::string::npos) << message;
    }
    fs::remove(colour_path);

    const std::string missing = tempPath("does_not_exist.pgm");
    try {
        loadBinaryImage(missing);
        FAIL() << "a missing file was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("does_not_exist.pgm"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace grasp::handpose
