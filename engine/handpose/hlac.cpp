#include "handpose/hlac.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <utility>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#if defined(__SSE2__) || defined(_M_X64)
#include <emmintrin.h>
#define GRASP_HLAC_SSE2 1
#endif

#include "core/errors.h"
#include "core/image_file.h"
namespace grasp::handpose {
namespace {

// How the counts are computed: every image row is packed into 64-bit words (bit x = pixel x), and each
// packed row is also kept shifted by r both ways, so that bit x of a shifted word is pixel x-r or x+r.
// For a reference row y the nine cells of the stretched 3x3 window are then nine words (rows y-r, y,
// y+r, each unshifted and shifted), and the count of mask m over 64 reference pixels at once is the
// popcount of the AND of its cells' words with the reference-column mask. Pixels outside the image are
// zero bits, which is the ZeroPad rule; Valid only narrows the reference rows and columns.

#if defined(__GNUC__) || defined(__clang__)
#define GRASP_HLAC_INLINE inline __attribute__((always_inline))
#else
#define GRASP_HLAC_INLINE inline
#endif

using Word = std::uint64_t;
constexpr int kWordBits = 64;
constexpr int kCentreBit = 4;  // cell 4 of the 3x3 string is the reference pixel itself
constexpr int kNoCell = -1;

// Compile-time guards on the table: every mask is 9 cells, uses the centre (else "count of positions
// where the pattern fits" would not be anchored at the reference pixel) and at most two other cells.
constexpr bool masksWellFormed() {
    for (const std::string_view cells : kHlac25Masks) {
        if (cells.size() != 9 || cells[kCentreBit] != '1') return false;
        int others = 0;
        for (std::size_t i = 0; i < cells.size(); ++i) others += (i != kCentreBit && cells[i] == '1') ? 1 : 0;
        if (others > 2) return false;
    }
    return true;
}
static_assert(masksWellFormed(), "each HLAC mask is a 9-cell string that uses the centre and at most 2 more cells");

// The cells a mask uses besides the centre, in 3x3 string order; kNoCell when fewer than two.
struct OtherCells {
    int first = kNoCell;
    int second = kNoCell;
};
constexpr std::array<OtherCells, kHlac25Size> buildOtherCells() {
    std::array<OtherCells, kHlac25Size> table{};
    for (std::size_t m = 0; m < kHlac25Masks.size(); ++m) {
        for (int i = 0; i < 9; ++i) {
            if (i == kCentreBit || kHlac25Masks[m][static_cast<std::size_t>(i)] != '1') continue;
            (table[m].first == kNoCell ? table[m].first : table[m].second) = i;
        }
    }
    return table;
}
constexpr std::array<OtherCells, kHlac25Size> kOtherCells = buildOtherCells();

// Which of a packed row's three planes a cell column reads: x - r, x, x + r.
enum Plane { kWest = 0, kSame = 1, kEast = 2, kPlanes = 3 };

// The packed image: for row y and plane p, `words` words at planes[(y * kPlanes + p) * words]. Row
// `rows` is all zeros and stands for every row outside the image. Small images use the inline buffer.
class PackedImage {
public:
    PackedImage(int rows, int words) : rows_(rows), words_(words) {
        const std::size_t n = static_cast<std::size_t>(rows + 1) * kPlanes * static_cast<std::size_t>(words);
        if (n > inline_.size()) {
            heap_.assign(n, 0);
            data_ = heap_.data();
        } else {
            data_ = inline_.data();
            std::fill_n(data_ + n - kPlanes * static_cast<std::size_t>(words), kPlanes * words, Word{0});
        }
    }
    PackedImage(const PackedImage&) = delete;
    PackedImage& operator=(const PackedImage&) = delete;

    int words() const { return words_; }
    Word* plane(int y, Plane p) {
        return data_ + (static_cast<std::size_t>(y) * kPlanes + p) * static_cast<std::size_t>(words_);
    }
    // Row y's planes, or the zero row when y lies outside the image.
    const Word* row(int y) const {
        const int clamped = (y < 0 || y >= rows_) ? rows_ : y;
        return data_ + static_cast<std::size_t>(clamped) * kPlanes * static_cast<std::size_t>(words_);
    }

private:
    int rows_;
    int words_;
    Word* data_ = nullptr;
    std::array<Word, 2048> inline_;  // 16 KiB: up to 680 rows of 64 columns without allocating
    std::vector<Word> heap_;
};

// Bits of up to 64 pixels px[0, n) (nonzero = foreground): bit i = pixel i, bits from n on are 0.
inline Word packWord(const std::uint8_t* px, int n) {
    Word bits = 0;
    int x = 0;
#ifdef GRASP_HLAC_SSE2
    const __m128i zero = _mm_setzero_si128();
    const auto background16 = [&](int at) {
        const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(px + at));
        return static_cast<Word>(static_cast<unsigned>(_mm_movemask_epi8(_mm_cmpeq_epi8(v, zero))));
    };
    if (n == kWordBits) {  // a full word, the common case: four blocks, constant shifts
        return ~(background16(0) | background16(16) << 16 | background16(32) << 32 | background16(48) << 48);
    }
    for (; x + 16 <= n; x += 16) {
        const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(px + x));
        const auto background = static_cast<unsigned>(_mm_movemask_epi8(_mm_cmpeq_epi8(v, zero)));
        bits |= static_cast<Word>(~background & 0xFFFFu) << x;
    }
#elif defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
    for (; x + 8 <= n; x += 8) {  // 8 bytes at a time; byte i of v is pixel x + i
        std::uint64_t v;
        std::memcpy(&v, px + x, sizeof v);
        v |= v >> 4;  // OR each byte's bits into its lowest bit
        v |= v >> 2;
        v |= v >> 1;
        v &= 0x0101010101010101ull;
        bits |= ((v * 0x0102040810204080ull) >> 56) << x;  // bit i = byte i
    }
#endif
    for (; x < n; ++x) bits |= static_cast<Word>(px[x] != 0) << x;
    return bits;
}

// Packs a row of `cols` pixels into ceil(cols / 64) words; bits past cols are 0.
void packRow(const std::uint8_t* px, int cols, Word* out, int words) {
    for (int w = 0; w < words; ++w) out[w] = packWord(px + w * kWordBits, std::min(kWordBits, cols - w * kWordBits));
}

// Word i of a packed row, 0 outside it.
inline Word wordAt(const Word* row, int words, long i) { return (i >= 0 && i < words) ? row[i] : Word{0}; }

// West plane: bit x of out is bit x - r of in (out = in << r across words); zeros shift in.
void shiftWest(const Word* in, int words, int r, Word* out) {
    const long q = r / kWordBits;
    const int b = r % kWordBits;
    for (long w = 0; w < words; ++w) {
        const Word lo = wordAt(in, words, w - q);
        out[w] = b == 0 ? lo : (lo << b) | (wordAt(in, words, w - q - 1) >> (kWordBits - b));
    }
}

// East plane: bit x of out is bit x + r of in (out = in >> r across words); zeros shift in.
void shiftEast(const Word* in, int words, int r, Word* out) {
    const long q = r / kWordBits;
    const int b = r % kWordBits;
    for (long w = 0; w < words; ++w) {
        const Word lo = wordAt(in, words, w + q);
        out[w] = b == 0 ? lo : (lo >> b) | (wordAt(in, words, w + q + 1) << (kWordBits - b));
    }
}

// Bits [lo, hi) of word w of a row: the reference columns x in [lo, hi) that word w holds.
Word columnMask(int w, int lo, int hi) {
    const int a = std::max(lo - w * kWordBits, 0);
    const int b = std::min(hi - w * kWordBits, kWordBits);
    if (b <= a) return 0;
    const Word ones = b - a == kWordBits ? ~Word{0} : (Word{1} << (b - a)) - 1;
    return ones << a;
}

GRASP_HLAC_INLINE int popcount64(Word v) {
#if defined(__GNUC__) || defined(__clang__)
    return __builtin_popcountll(v);
#else
    v = v - ((v >> 1) & 0x5555555555555555ull);
    v = (v & 0x3333333333333333ull) + ((v >> 2) & 0x3333333333333333ull);
    v = (v + (v >> 4)) & 0x0F0F0F0F0F0F0F0Full;
    return static_cast<int>((v * 0x0101010101010101ull) >> 56);
#endif
}

// The word of reference pixels of mask M: the centre word `c` ANDed with the words of its other cells.
template <std::size_t M>
GRASP_HLAC_INLINE Word maskWord(const Word (&cell)[9], Word c) {
    constexpr OtherCells o = kOtherCells[M];
    if constexpr (o.first != kNoCell) c &= cell[o.first];
    if constexpr (o.second != kNoCell) c &= cell[o.second];
    return c;
}

template <std::size_t... M>
GRASP_HLAC_INLINE void addCounts(const Word (&cell)[9], Word c, std::uint64_t* counts, std::index_sequence<M...>) {
    ((counts[M] += static_cast<std::uint64_t>(popcount64(maskWord<M>(cell, c)))), ...);
}

// Adds the counts of reference rows [y0, y1), reference columns given per word by col_mask, with
// displacement r. kWords is the number of words per row when known at compile time (0: img.words()).
// Inlined, with its helpers, into the entry points below, which differ only in the popcount
// instruction the compiler may use.
template <int kWords>
GRASP_HLAC_INLINE void countRows(const PackedImage& img, int y0, int y1, int r, const Word* col_mask,
                                 std::uint64_t* counts) {
    const int words = kWords > 0 ? kWords : img.words();
    for (int y = y0; y < y1; ++y) {
        const Word* up = img.row(y - r);
        const Word* mid = img.row(y);
        const Word* down = img.row(y + r);
        for (int w = 0; w < words; ++w) {
            const Word c = mid[kSame * words + w] & col_mask[w];
            if (c == 0) continue;  // every mask uses the centre
            const Word cell[9] = {
                up[kWest * words + w],  up[kSame * words + w],   up[kEast * words + w],   mid[kWest * words + w], c,
                mid[kEast * words + w], down[kWest * words + w], down[kSame * words + w], down[kEast * words + w]};
            addCounts(cell, c, counts, std::make_index_sequence<kHlac25Size>{});
        }
    }
}

// Rows of up to 64 columns (one word, the hand crops) get a loop of their own.
GRASP_HLAC_INLINE void countAllRows(const PackedImage& img, int y0, int y1, int r, const Word* col_mask,
                                    std::uint64_t* counts) {
    if (img.words() == 1) {
        countRows<1>(img, y0, y1, r, col_mask, counts);
    } else {
        countRows<0>(img, y0, y1, r, col_mask, counts);
    }
}

#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__)) && !defined(__POPCNT__)
// x86 builds for the baseline ISA have no popcount instruction; nearly every x86-64 CPU has one, so the
// same loop is compiled twice and the CPU picks.
__attribute__((target("popcnt"))) void countAllPopcnt(const PackedImage& img, int y0, int y1, int r,
                                                      const Word* col_mask, std::uint64_t* counts) {
    countAllRows(img, y0, y1, r, col_mask, counts);
}
void countAllPortable(const PackedImage& img, int y0, int y1, int r, const Word* col_mask, std::uint64_t* counts) {
    countAllRows(img, y0, y1, r, col_mask, counts);
}
void countAll(const PackedImage& img, int y0, int y1, int r, const Word* col_mask, std::uint64_t* counts) {
    static const bool has_popcnt = __builtin_cpu_supports("popcnt");
    (has_popcnt ? countAllPopcnt : countAllPortable)(img, y0, y1, r, col_mask, counts);
}
#else
void countAll(const PackedImage& img, int y0, int y1, int r, const Word* col_mask, std::uint64_t* counts) {
    countAllRows(img, y0, y1, r, col_mask, counts);
}
#endif

}  // namespace

std::array<std::uint64_t, kHlac25Size> hlac25Counts(const cv::Mat& binary, const HlacOptions& options) {
    if (binary.empty()) throw InputError("hlac25Counts: the image is empty");
    if (binary.type() != CV_8UC1) {
        throw InputError("hlac25Counts: expected a CV_8UC1 binary image, got type " + cv::typeToString(binary.type()));
    }
    const int r = options.width;
    if (r < 1) throw InputError("hlac25Counts: width must be >= 1 pixel, got " + std::to_string(r));

    std::array<std::uint64_t, kHlac25Size> counts{};
    // Reference pixels: all of them (ZeroPad), or rows and columns r..size-1-r (Valid; none when the
    // image is smaller than 2r+1).
    const int margin = options.border == HlacBorder::Valid ? r : 0;
    if (binary.rows - margin <= margin || binary.cols - margin <= margin) return counts;

    const int words = (binary.cols + kWordBits - 1) / kWordBits;
    PackedImage img(binary.rows, words);
    for (int y = 0; y < binary.rows; ++y) {
        Word* same = img.plane(y, kSame);
        packRow(binary.ptr<std::uint8_t>(y), binary.cols, same, words);
        if (words == 1) {
            *img.plane(y, kWest) = r < kWordBits ? *same << r : 0;
            *img.plane(y, kEast) = r < kWordBits ? *same >> r : 0;
        } else {
            shiftWest(same, words, r, img.plane(y, kWest));
            shiftEast(same, words, r, img.plane(y, kEast));
        }
    }
    std::vector<Word> heap_mask;
    Word inline_mask[16];
    Word* col_mask = inline_mask;
    if (words > 16) {
        heap_mask.resize(static_cast<std::size_t>(words));
        col_mask = heap_mask.data();
    }
    for (int w = 0; w < words; ++w) col_mask[w] = columnMask(w, margin, binary.cols - margin);

    // A row offset of rows or more leaves the image either way; clamping keeps y + r from overflowing.
    countAll(img, margin, binary.rows - margin, std::min(r, binary.rows), col_mask, counts.data());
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
    const cv::Mat image = readImageFile(path);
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
            throw InputError(path + ": not a binary image: pixel (x " + std::to_string(x) + ", y " + std::to_string(y) +
                             ") has value " + std::to_string(v) + " but the foreground value is " +
                             std::to_string(foreground) + " (expected only 0 and one other value)");
        }
    }
    cv::Mat binary;
    cv::compare(image, 0, binary, cv::CMP_NE);  // 0 / 255
    return binary;
}

}  // namespace grasp::handpose
