#include "handpose/nn_index.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <Eigen/Eigenvalues>

#if defined(__SSE2__) || defined(_M_X64)
#include <emmintrin.h>
#define GRASP_NN_SSE2 1
#endif

namespace grasp::handpose {
namespace {

constexpr int kChunk = 8;  // dimensions accumulated between two early-termination checks
constexpr double kInf = std::numeric_limits<double>::infinity();

// Quantised rotated coordinates (see nn_index.h): blocks of kLanes rows, groups of kGroupAxes axes,
// within a group pairs of axes per lane, so that one multiply-add gives each lane the squares of
// two axes. Codes lie in [0, kMaxCode]; two squared differences fit in an int16 multiply-add and a
// group's four pairs in int32 without overflow.
constexpr std::size_t kLanes = 4;
constexpr std::size_t kGroupAxes = 8;
constexpr std::size_t kGroupPairs = kGroupAxes / 2;
constexpr std::size_t kGroupCodes = kGroupAxes * kLanes;  // int16 per block and group (64 bytes)
constexpr int kMaxCode = 16383;
static_assert(2.0 * kMaxCode * kMaxCode * kGroupPairs < 2147483647.0, "a group's sum must fit in int32");
constexpr std::size_t kFirstGroups = 2;  // groups every visited block sums (stored together per block)
constexpr std::size_t kRunBlocks = 4;    // blocks per step of the walk, their first groups interleaved

// The k best hits so far, kept sorted by (distance^2, id).
class TopK {
public:
    explicit TopK(int k) : k_(static_cast<std::size_t>(std::max(k, 1))) { best_.reserve(k_ + 1); }

    bool full() const { return best_.size() == k_; }
    // Squared distance a row must not exceed to be able to enter (ties enter when the id is smaller).
    double bound() const { return best_.size() < k_ ? kInf : best_.back().first; }

    void offer(double d2, std::int64_t id) {
        if (best_.size() == k_ && (d2 > best_.back().first || (d2 == best_.back().first && id > best_.back().second)))
            return;
        const std::pair<double, std::int64_t> item{d2, id};
        best_.insert(std::upper_bound(best_.begin(), best_.end(), item), item);
        if (best_.size() > k_) best_.pop_back();
    }

    std::vector<NnIndex::Hit> hits() const {
        std::vector<NnIndex::Hit> out;
        out.reserve(best_.size());
        for (const auto& [d2, id] : best_) out.push_back({id, std::sqrt(d2)});
        return out;
    }

private:
    std::size_t k_;
    std::vector<std::pair<double, std::int64_t>> best_;
};

// Squared distance, or a value > bound as soon as the partial sum passes it. The one definition of a
// reported distance: search() and searchBruteForce() both call it on the stored rows.
inline double partialDistance2(const float* a, const float* b, int dims, double bound) {
    double sum = 0.0;
    int i = 0;
    for (; i + kChunk <= dims; i += kChunk) {
        float s = 0.0f;  // 8 terms in float, then widened: exact enough and vectorisable
        for (int j = 0; j < kChunk; ++j) {
            const float d = a[i + j] - b[i + j];
            s += d * d;
        }
        sum += static_cast<double>(s);
        if (sum > bound) return sum;
    }
    for (; i < dims; ++i) {
        const double d = static_cast<double>(a[i]) - static_cast<double>(b[i]);
        sum += d * d;
    }
    return sum;
}

// The smallest float >= t (infinity for t beyond the float range or NaN).
float floatAtLeast(double t) {
    if (!(t < static_cast<double>(std::numeric_limits<float>::max()))) return std::numeric_limits<float>::infinity();
    float f = static_cast<float>(t);
    if (static_cast<double>(f) < t) f = std::nextafter(f, std::numeric_limits<float>::infinity());
    return f;
}

// The code of a coordinate: round((z - lo) / scale) clamped to [0, kMaxCode] (NaN gives 0). Clamping
// is 1-Lipschitz, so |code(a) - code(b)| <= |a - b| / scale + 1 holds for every a and b.
inline std::int16_t quantise(double z, double lo, double inv_scale) {
    const double u = (z - lo) * inv_scale;
    if (!(u > 0.0)) return 0;
    if (u >= kMaxCode) return static_cast<std::int16_t>(kMaxCode);
    return static_cast<std::int16_t>(std::lround(u));
}

// Four float lanes (one per row of a block) holding a running sum of squared code differences.
#ifdef GRASP_NN_SSE2
using Acc = __m128;
inline Acc accZero() { return _mm_setzero_ps(); }
// acc plus, per lane, the sum over one group of axes of (row code - query code)^2: exact in int32,
// then widened (rounded to float).
inline Acc addGroup(Acc acc, const std::int16_t* x, const std::int16_t* q) {
    static_assert(kGroupPairs == 4, "four pairs below");
    const auto pair = [&](std::size_t p) {
        const __m128i d = _mm_sub_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(x + p * 2 * kLanes)),
                                        _mm_loadu_si128(reinterpret_cast<const __m128i*>(q + p * 2 * kLanes)));
        return _mm_madd_epi16(d, d);
    };
    const __m128i s = _mm_add_epi32(_mm_add_epi32(pair(0), pair(1)), _mm_add_epi32(pair(2), pair(3)));
    return _mm_add_ps(acc, _mm_cvtepi32_ps(s));
}
// Bit l set when lane l <= limit.
inline unsigned lanesAtMost(Acc a, float limit) {
    return static_cast<unsigned>(_mm_movemask_ps(_mm_cmple_ps(a, _mm_set1_ps(limit))));
}
#else
struct Acc {
    float v[kLanes];
};
inline Acc accZero() { return {}; }
inline Acc addGroup(Acc acc, const std::int16_t* x, const std::int16_t* q) {
    for (std::size_t l = 0; l < kLanes; ++l) {
        std::int32_t s = 0;
        for (std::size_t p = 0; p < kGroupPairs; ++p) {
            for (std::size_t e = 0; e < 2; ++e) {
                const std::int32_t d = x[(p * kLanes + l) * 2 + e] - q[(p * kLanes + l) * 2 + e];
                s += d * d;
            }
        }
        acc.v[l] += static_cast<float>(s);
    }
    return acc;
}
inline unsigned lanesAtMost(Acc a, float limit) {
    unsigned mask = 0;
    for (std::size_t l = 0; l < kLanes; ++l) mask |= (a.v[l] <= limit ? 1u : 0u) << l;
    return mask;
}
#endif

constexpr unsigned kLaneCount[16] = {0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4};

// Where NnIndex::codes_ keeps the codes of a block's group: the first groups of a block lie together
// (every visited block reads them), then each later group for all blocks, block after block.
inline std::size_t groupOffset(std::size_t block, std::size_t group, std::size_t groups, std::size_t blocks) {
    const std::size_t first = std::min(kFirstGroups, groups);
    const std::size_t slot = group < first ? block * first + group : blocks * first + (group - first) * blocks + block;
    return slot * kGroupCodes;
}

// Position of (lane, axis within the group) inside a group's codes: pairs of axes per lane.
inline std::size_t codeSlot(std::size_t lane, std::size_t axis_in_group) {
    return (axis_in_group / 2 * kLanes + lane) * 2 + axis_in_group % 2;
}

// The first groups of kRunBlocks consecutive blocks (their codes one after the other from `run`):
// the blocks' sums are independent chains, interleaved.
inline void firstGroupsRun(const std::int16_t* run, const std::int16_t* q, Acc (&acc)[kRunBlocks]) {
    static_assert(kRunBlocks == 4, "four accumulators below");
    constexpr std::size_t kBlock = kFirstGroups * kGroupCodes;
    Acc a0 = accZero(), a1 = accZero(), a2 = accZero(), a3 = accZero();
    for (std::size_t g = 0; g < kFirstGroups; ++g) {
        const std::int16_t* x = run + g * kGroupCodes;
        const std::int16_t* qg = q + g * kGroupCodes;
        a0 = addGroup(a0, x, qg);
        a1 = addGroup(a1, x + kBlock, qg);
        a2 = addGroup(a2, x + 2 * kBlock, qg);
        a3 = addGroup(a3, x + 3 * kBlock, qg);
    }
    acc[0] = a0;
    acc[1] = a1;
    acc[2] = a2;
    acc[3] = a3;
}

// What one search reads of a built index (the walk lives outside the class).
struct IndexView {
    std::size_t rows = 0;
    int dims = 0;
    std::size_t blocks = 0;  // rows / kLanes, rounded up
    std::size_t groups = 0;  // dims / kGroupAxes, rounded up
    const float* data = nullptr;
    const std::int64_t* ids = nullptr;
    const std::int32_t* groups_of_rows = nullptr;
    const double* mean = nullptr;
    const double* basis = nullptr;
    const double* key = nullptr;
    const double* code_lo = nullptr;
    double code_scale = 1.0;
    const std::int16_t* codes = nullptr;
    double max_spread = 0.0;
    double basis_error = 0.0;
};

// z = basis * (x - mean) in double: the rotated coordinates of x (z[0] is its key). Returns the L1
// norm of x - mean, which bounds every |z[a]| and so the rounding of z.
double rotate(const float* x, int dims, const double* mean, const double* basis, double* centred, double* z) {
    double spread = 0.0;
    for (int j = 0; j < dims; ++j) {
        centred[j] = static_cast<double>(x[j]) - mean[j];
        spread += std::abs(centred[j]);
    }
    for (int a = 0; a < dims; ++a) {
        const double* axis = basis + static_cast<std::size_t>(a) * static_cast<std::size_t>(dims);
        double s = 0.0;
        for (int j = 0; j < dims; ++j) s += axis[j] * centred[j];
        z[a] = s;
    }
    return spread;
}

// A small buffer on the stack, on the heap past N elements; zero-filled.
template <typename T, std::size_t N>
class Scratch {
public:
    explicit Scratch(std::size_t n) {
        if (n > N) {
            heap_.resize(n);
            data_ = heap_.data();
        } else {
            std::fill_n(inline_, n, T{});
        }
    }
    Scratch(const Scratch&) = delete;
    Scratch& operator=(const Scratch&) = delete;
    T* data() { return data_; }
    const T* data() const { return data_; }

private:
    T inline_[N];
    std::vector<T> heap_;
    T* data_ = inline_;
};

// One search: the walk outwards from the query's key, block by block, with the bounds of nn_index.h.
//
// Rounding: a row can only enter when its exact (float-summed) d2 <= bound, so its true distance is
// at most radius = sqrt(bound (1 + 4e-6) + tiny) (partialDistance2 is within 10 float ulps per
// chunk). Its true rotated distance is then at most rho = radius * stretch (the basis is orthonormal
// up to basis_error), and so is its true key gap; the computed key gap and each computed rotated
// difference are off by at most key_err. Each axis's code difference is at most |difference| / scale
// + 1 (two roundings, clamping only shrinks it), so over m axes the code distance is at most
// (rho + key_err sqrt(m)) / scale + sqrt(m); the int sums are exact and the float sums of a few of
// them within a few float ulps.
class BlockSearch {
public:
    BlockSearch(const IndexView& index, const float* vector, const NnIndex::Query& query)
        : ix_(index), vector_(vector), query_(query), top_(query.k), q_(index.groups * kGroupCodes),
          limits_(index.groups) {
        const auto d = static_cast<std::size_t>(ix_.dims);
        Scratch<double, 128> centred(d), z(d);
        const double spread = rotate(vector, ix_.dims, ix_.mean, ix_.basis, centred.data(), z.data());
        qkey_ = d > 0 ? z.data()[0] : 0.0;
        const double inv_scale = 1.0 / ix_.code_scale;
        for (std::size_t a = 0; a < d; ++a) {
            const std::int16_t code = quantise(z.data()[a], ix_.code_lo[a], inv_scale);
            std::int16_t* group = q_.data() + a / kGroupAxes * kGroupCodes;
            for (std::size_t l = 0; l < kLanes; ++l) group[codeSlot(l, a % kGroupAxes)] = code;
        }
        key_err_ = (static_cast<double>(d) + 2.0) * 0x1p-50 * (ix_.max_spread + spread);
        stretch_ = std::sqrt(1.0 + static_cast<double>(d) * ix_.basis_error + 1e-12) * (1.0 + 1e-12);
        std::fill_n(limits_.data(), ix_.groups, std::numeric_limits<float>::infinity());
    }

    std::vector<NnIndex::Hit> run(std::size_t& visited) {
        const std::size_t blocks = ix_.blocks;
        const auto pos = static_cast<std::size_t>(std::lower_bound(ix_.key, ix_.key + ix_.rows, qkey_) - ix_.key);
        std::size_t left = std::min(pos, ix_.rows - 1) / kLanes, right = left;  // blocks [left, right) visited
        for (;;) {
            const bool left_open = left > 0, right_open = right < blocks;
            if (!left_open && !right_open) break;
            // The nearest row of each side's next block; a first right block may start below the query.
            const double right_gap = right_open ? ix_.key[right * kLanes] - qkey_ : kInf;
            const double left_gap = left_open ? qkey_ - ix_.key[left * kLanes - 1] : kInf;
            const bool take_right = left_open && right_open ? right_gap <= left_gap : right_open;
            if ((take_right ? right_gap : left_gap) > gap_limit_) break;  // the other side's gap is larger
            if (take_right) {
                const std::size_t count = std::min(kRunBlocks, blocks - right);
                visitRun(right, count);
                right += count;
            } else {
                const std::size_t count = std::min(kRunBlocks, left);
                left -= count;
                visitRun(left, count);
            }
        }
        visited = visited_;
        return top_.hits();
    }

private:
    // Blocks [first, first + count): the code distance over the first groups for all of them at once
    // (no branch between them, so their chains overlap), then per block the later groups while a lane
    // is left, then the exact distance of the lanes left.
    void visitRun(std::size_t first, std::size_t count) {
        unsigned lanes[kRunBlocks];
        for (std::size_t i = 0; i < count; ++i) lanes[i] = groupLanes(first + i);
        const std::size_t groups = ix_.groups;
        const std::size_t first_groups = std::min(kFirstGroups, groups);
        Acc acc[kRunBlocks];
        if (count == kRunBlocks && first_groups == kFirstGroups) {
            firstGroupsRun(codes(first, 0), q_.data(), acc);
        } else {
            for (std::size_t i = 0; i < count; ++i) {
                acc[i] = accZero();
                for (std::size_t g = 0; g < first_groups; ++g) acc[i] = addGroup(acc[i], codes(first + i, g), q(g));
            }
        }
        for (std::size_t i = 0; i < count; ++i) {
            unsigned live = groups == 0 ? lanes[i] : lanes[i] & lanesAtMost(acc[i], limits_.data()[first_groups - 1]);
            for (std::size_t g = first_groups; live != 0 && g < groups; ++g) {
                acc[i] = addGroup(acc[i], codes(first + i, g), q(g));
                live &= lanesAtMost(acc[i], limits_.data()[g]);
            }
            if (live != 0) exactLanes(first + i, live);
        }
    }

    const std::int16_t* codes(std::size_t block, std::size_t group) const {
        return ix_.codes + groupOffset(block, group, ix_.groups, ix_.blocks);
    }
    const std::int16_t* q(std::size_t group) const { return q_.data() + group * kGroupCodes; }

    // The lanes of a block holding a row of the query's group (counted as visited).
    unsigned groupLanes(std::size_t block) {
        const std::size_t first = block * kLanes;
        const std::size_t rows = std::min(kLanes, ix_.rows - first);
        unsigned lanes = (1u << rows) - 1;
        if (query_.group >= 0) {
            for (std::size_t l = 0; l < rows; ++l) {
                if (ix_.groups_of_rows[first + l] != query_.group) lanes &= ~(1u << l);
            }
        }
        visited_ += kLaneCount[lanes];
        return lanes;
    }

    // The exact distance of the given lanes of a block, offered to the top k.
    void exactLanes(std::size_t block, unsigned lanes) {
        const auto d = static_cast<std::size_t>(ix_.dims);
        for (std::size_t l = 0; l < kLanes; ++l) {
            if (!(lanes & (1u << l))) continue;
            const std::size_t row = block * kLanes + l;
            if (ix_.ids[row] == query_.exclude_id) continue;
            const double bound = top_.bound();
            const double d2 = partialDistance2(vector_, ix_.data + row * d, ix_.dims, bound);
            if (!(d2 <= bound)) continue;
            top_.offer(d2, ix_.ids[row]);
            updateLimits();
        }
    }

    void updateLimits() {
        if (!top_.full()) return;
        const double dims = static_cast<double>(ix_.dims);
        const double rho = std::sqrt(top_.bound() * (1.0 + 4e-6) + dims * 0x1p-140) * stretch_;
        gap_limit_ = rho + key_err_;
        const double inv_scale = (1.0 + 1e-12) / ix_.code_scale;
        const double sum_rounding = 1.0 + static_cast<double>(ix_.groups + 1) * 0x1p-22;  // int -> float, adds
        for (std::size_t g = 0; g < ix_.groups; ++g) {
            const auto axes = std::min((g + 1) * kGroupAxes, static_cast<std::size_t>(ix_.dims));
            const double root_m = std::sqrt(static_cast<double>(axes));
            const double r = (rho + key_err_ * root_m) * inv_scale + root_m * (1.0 + 1e-9);
            limits_.data()[g] = floatAtLeast(r * r * sum_rounding);
        }
    }

    const IndexView& ix_;
    const float* vector_;
    const NnIndex::Query& query_;
    TopK top_;
    Scratch<std::int16_t, 16 * kGroupCodes> q_;  // the query's codes, laid out like one block's
    Scratch<float, 16> limits_;  // per group: largest code distance^2 up to its end that may still enter
    double qkey_ = 0.0;
    double key_err_ = 0.0;  // bound on the rounding of a computed key gap or rotated difference
    double stretch_ = 1.0;  // bound on |basis * x| / |x|
    double gap_limit_ = kInf;
    std::size_t visited_ = 0;
};

// An orthonormal basis of principal axes (row a = axis a, decreasing variance) from a sample of the
// rows (every step-th); the identity when there is too little data or the solver fails. Any
// orthonormal basis keeps the search exact; principal axes make it fast.
std::vector<double> principalBasis(const std::vector<float>& data, std::size_t n, std::size_t d, std::size_t step,
                                   const std::vector<double>& mean) {
    std::vector<double> basis(d * d, 0.0);
    for (std::size_t a = 0; a < d; ++a) basis[a * d + a] = 1.0;
    if (n < 2 || d < 2) return basis;

    Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(d), static_cast<Eigen::Index>(d));
    Eigen::VectorXd centred(static_cast<Eigen::Index>(d));
    for (std::size_t r = 0; r < n; r += step) {
        for (std::size_t j = 0; j < d; ++j) centred[static_cast<Eigen::Index>(j)] = data[r * d + j] - mean[j];
        cov.selfadjointView<Eigen::Lower>().rankUpdate(centred);
    }
    const Eigen::MatrixXd full = cov.selfadjointView<Eigen::Lower>();
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(full);
    if (solver.info() != Eigen::Success || !solver.eigenvectors().allFinite()) return basis;
    const Eigen::MatrixXd& vectors = solver.eigenvectors();  // columns, ascending eigenvalues
    for (std::size_t a = 0; a < d; ++a)
        for (std::size_t j = 0; j < d; ++j)
            basis[a * d + j] = vectors(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(d - 1 - a));
    return basis;
}

// Largest |(basis basis^T - I)_ab|: how far the rows are from orthonormal.
double orthonormalityError(const std::vector<double>& basis, std::size_t d) {
    double worst = 0.0;
    for (std::size_t a = 0; a < d; ++a) {
        for (std::size_t b = a; b < d; ++b) {
            double s = 0.0;
            for (std::size_t j = 0; j < d; ++j) s += basis[a * d + j] * basis[b * d + j];
            worst = std::max(worst, std::abs(s - (a == b ? 1.0 : 0.0)));
        }
    }
    return worst;
}

// The codes' offsets per axis and their one scale, from the rotated sample rows: the sample's range
// with a margin (coordinates outside it are clamped, which keeps the bounds valid).
void codeRange(const std::vector<float>& data, std::size_t n, std::size_t d, std::size_t step, const double* mean,
               const double* basis, std::vector<double>& lo, double& scale) {
    std::vector<double> hi(d, -kInf), centred(d), z(d);
    lo.assign(d, kInf);
    for (std::size_t r = 0; r < n; r += step) {
        rotate(data.data() + r * d, static_cast<int>(d), mean, basis, centred.data(), z.data());
        for (std::size_t a = 0; a < d; ++a) {
            lo[a] = std::min(lo[a], z[a]);
            hi[a] = std::max(hi[a], z[a]);
        }
    }
    double span = 0.0;
    for (std::size_t a = 0; a < d; ++a) span = std::max(span, hi[a] - lo[a]);
    scale = span > 0.0 && std::isfinite(span) ? span * 1.1 / kMaxCode : 1.0;
    for (std::size_t a = 0; a < d; ++a) {
        const double margin = (kMaxCode * scale - (hi[a] - lo[a])) / 2.0;
        lo[a] = std::isfinite(lo[a]) && std::isfinite(hi[a]) ? lo[a] - margin : 0.0;
    }
}

// Every row's codes, written in the layout of NnIndex::codes_ (`codes` is zero and sized for it), a
// chunk of rows at a time through one matrix product. Any summation order is covered by the rounding
// bounds, so these need not be summed like the query's rotate() or the keys.
void encodeRows(const std::vector<float>& data, std::size_t n, std::size_t d, const std::vector<double>& mean,
                const std::vector<double>& basis, const std::vector<double>& code_lo, double code_scale,
                std::vector<std::int16_t>& codes) {
    using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    const auto dims = static_cast<Eigen::Index>(d);
    const Eigen::Map<const RowMatrix> b(basis.data(), dims, dims);
    const double inv_scale = 1.0 / code_scale;
    const std::size_t blocks = (n + kLanes - 1) / kLanes;
    const std::size_t groups = (d + kGroupAxes - 1) / kGroupAxes;
    constexpr std::size_t kChunkRows = 2048;
    RowMatrix centred, z;
    for (std::size_t first = 0; first < n && d > 0; first += kChunkRows) {
        const std::size_t rows = std::min(kChunkRows, n - first);
        centred.resize(static_cast<Eigen::Index>(rows), dims);
        for (std::size_t r = 0; r < rows; ++r) {
            double* c = centred.data() + r * d;  // row-major
            for (std::size_t j = 0; j < d; ++j) c[j] = static_cast<double>(data[(first + r) * d + j]) - mean[j];
        }
        z.noalias() = centred * b.transpose();
        for (std::size_t r = 0; r < rows; ++r) {
            const std::size_t row = first + r;
            const double* zr = z.data() + r * d;
            for (std::size_t g = 0; g < groups; ++g) {
                std::int16_t* group = codes.data() + groupOffset(row / kLanes, g, groups, blocks);
                for (std::size_t a = g * kGroupAxes; a < std::min(d, (g + 1) * kGroupAxes); ++a)
                    group[codeSlot(row % kLanes, a - g * kGroupAxes)] = quantise(zr[a], code_lo[a], inv_scale);
            }
        }
    }
}

}  // namespace

NnIndex::NnIndex(const NnIndex& other) { copyFrom(other); }

NnIndex::NnIndex(NnIndex&& other) noexcept { moveFrom(other); }

NnIndex& NnIndex::operator=(const NnIndex& other) {
    if (this != &other) {
        NnIndex copy(other);  // all or nothing
        moveFrom(copy);
    }
    return *this;
}

NnIndex& NnIndex::operator=(NnIndex&& other) noexcept {
    if (this != &other) moveFrom(other);
    return *this;
}

void NnIndex::copyFrom(const NnIndex& other) {
    const std::lock_guard<std::mutex> lock(other.build_mutex_);  // not while `other` builds lazily
    dims_ = other.dims_;
    data_ = other.data_;
    ids_ = other.ids_;
    groups_ = other.groups_;
    mean_ = other.mean_;
    basis_ = other.basis_;
    key_ = other.key_;
    code_lo_ = other.code_lo_;
    code_scale_ = other.code_scale_;
    codes_ = other.codes_;
    max_spread_ = other.max_spread_;
    basis_error_ = other.basis_error_;
    built_.store(other.built_.load(std::memory_order_acquire), std::memory_order_release);
    last_visited_.store(other.last_visited_.load(std::memory_order_relaxed), std::memory_order_relaxed);
}

void NnIndex::moveFrom(NnIndex& other) noexcept {
    dims_ = other.dims_;
    data_ = std::move(other.data_);
    ids_ = std::move(other.ids_);
    groups_ = std::move(other.groups_);
    mean_ = std::move(other.mean_);
    basis_ = std::move(other.basis_);
    key_ = std::move(other.key_);
    code_lo_ = std::move(other.code_lo_);
    code_scale_ = other.code_scale_;
    codes_ = std::move(other.codes_);
    max_spread_ = other.max_spread_;
    basis_error_ = other.basis_error_;
    built_.store(other.built_.load(std::memory_order_acquire), std::memory_order_release);
    last_visited_.store(other.last_visited_.load(std::memory_order_relaxed), std::memory_order_relaxed);
    // `other` is left empty and unbuilt (a moved-from vector is only guaranteed valid, not empty).
    other.data_.clear();
    other.ids_.clear();
    other.groups_.clear();
    other.key_.clear();
    other.codes_.clear();
    other.built_.store(false, std::memory_order_release);
}

void NnIndex::reserve(std::size_t rows) {
    data_.reserve(rows * static_cast<std::size_t>(dims_));
    ids_.reserve(rows);
    groups_.reserve(rows);
}

void NnIndex::add(std::int64_t id, const float* vector, int group) {
    data_.insert(data_.end(), vector, vector + dims_);
    ids_.push_back(id);
    groups_.push_back(group);
    built_.store(false, std::memory_order_release);
}

void NnIndex::build() {
    const std::lock_guard<std::mutex> lock(build_mutex_);
    buildLocked();
    built_.store(true, std::memory_order_release);
}

void NnIndex::ensureBuilt() const {
    if (built_.load(std::memory_order_acquire)) return;
    const std::lock_guard<std::mutex> lock(build_mutex_);
    if (built_.load(std::memory_order_relaxed)) return;  // another search built it meanwhile
    buildLocked();
    built_.store(true, std::memory_order_release);
}

void NnIndex::buildLocked() const {
    const std::size_t n = ids_.size();
    const auto d = static_cast<std::size_t>(dims_);
    const std::size_t step = std::max<std::size_t>(1, n / 20000);  // a sample is plenty for axes and ranges
    mean_.assign(d, 0.0);
    for (std::size_t r = 0; r < n; ++r)
        for (std::size_t j = 0; j < d; ++j) mean_[j] += data_[r * d + j];
    for (double& m : mean_) m /= static_cast<double>(std::max<std::size_t>(n, 1));
    basis_ = principalBasis(data_, n, d, step, mean_);
    basis_error_ = orthonormalityError(basis_, d);
    codeRange(data_, n, d, step, mean_.data(), basis_.data(), code_lo_, code_scale_);

    // Keys (rotated axis 0), then the rows in key order, then their codes.
    std::vector<double> key(n, 0.0);
    max_spread_ = 0.0;
    for (std::size_t r = 0; r < n; ++r) {
        double s = 0.0, spread = 0.0;
        for (std::size_t j = 0; j < d; ++j) {
            const double c = static_cast<double>(data_[r * d + j]) - mean_[j];
            s += basis_[j] * c;
            spread += std::abs(c);
        }
        key[r] = s;
        max_spread_ = std::max(max_spread_, spread);
    }
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key[a] < key[b]; });

    std::vector<float> data(n * d);
    std::vector<std::int64_t> ids(n);
    std::vector<std::int32_t> row_groups(n);
    key_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const std::size_t src = order[i];
        std::copy_n(data_.data() + src * d, d, data.data() + i * d);
        ids[i] = ids_[src];
        row_groups[i] = groups_[src];
        key_[i] = key[src];
    }
    data_ = std::move(data);
    ids_ = std::move(ids);
    groups_ = std::move(row_groups);

    const std::size_t blocks = (n + kLanes - 1) / kLanes;
    const std::size_t groups = (d + kGroupAxes - 1) / kGroupAxes;
    codes_.assign(blocks * groups * kGroupCodes, 0);  // padding lanes and axes: code 0, never read as rows
    encodeRows(data_, n, d, mean_, basis_, code_lo_, code_scale_, codes_);
}

std::vector<NnIndex::Hit> NnIndex::search(const float* vector, const Query& query) const {
    ensureBuilt();
    if (ids_.empty()) {
        last_visited_.store(0, std::memory_order_relaxed);
        return {};
    }
    IndexView view;
    view.rows = ids_.size();
    view.dims = dims_;
    view.blocks = (view.rows + kLanes - 1) / kLanes;
    view.groups = (static_cast<std::size_t>(dims_) + kGroupAxes - 1) / kGroupAxes;
    view.data = data_.data();
    view.ids = ids_.data();
    view.groups_of_rows = groups_.data();
    view.mean = mean_.data();
    view.basis = basis_.data();
    view.key = key_.data();
    view.code_lo = code_lo_.data();
    view.code_scale = code_scale_;
    view.codes = codes_.data();
    view.max_spread = max_spread_;
    view.basis_error = basis_error_;
    std::size_t visited = 0;
    std::vector<Hit> hits = BlockSearch(view, vector, query).run(visited);
    last_visited_.store(visited, std::memory_order_relaxed);
    return hits;
}

std::vector<NnIndex::Hit> NnIndex::searchBruteForce(const float* vector, const Query& query) const {
    const auto d = static_cast<std::size_t>(dims_);
    TopK top(query.k);
    for (std::size_t row = 0; row < ids_.size(); ++row) {
        if (query.group >= 0 && groups_[row] != query.group) continue;
        if (ids_[row] == query.exclude_id) continue;
        top.offer(partialDistance2(vector, data_.data() + row * d, dims_, std::numeric_limits<double>::infinity()),
                  ids_[row]);
    }
    return top.hits();
}

}  // namespace grasp::handpose
