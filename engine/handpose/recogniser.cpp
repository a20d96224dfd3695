#include "handpose/recogniser.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

#include "core/errors.h"

namespace grasp::handpose {

std::string groupName(ApproachGroup group) {
    switch (group) {
        case ApproachGroup::X: return "x";
        case ApproachGroup::Y: return "y";
        case ApproachGroup::Z: return "z";
        case ApproachGroup::None: break;
    }
    return "none";
}

ApproachGroup parseApproachGroup(const std::string& text) {
    std::string t;
    for (const char c : text) t += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (t.empty() || t == "none") return ApproachGroup::None;
    if (t == "x") return ApproachGroup::X;
    if (t == "y") return ApproachGroup::Y;
    if (t == "z") return ApproachGroup::Z;
    throw InputError("approach group '" + text + "' is not one of x, y, z, none");
}

RecogniserOptions RecogniserOptions::paper() { return RecogniserOptions{}; }

RecogniserOptions RecogniserOptions::best() {
    // Chosen by the figures in docs/database.md: counts at widths 1, 2, 4 and 8 (fine and coarse
    // shape) of the cleaned silhouette and of it turned and scaled by its moments (the hand's
    // orientation tells some types apart; the normalised shape holds across sessions), z-scored,
    // projected onto the linear discriminants, then a 3-NN vote.
    RecogniserOptions o;
    o.features.widths = {1, 2, 4, 8};
    o.features.border = HlacBorder::Valid;
    o.features.prep = SilhouettePrep::CleanAndNormalised;
    o.normalisation = HlacNormalisation::Raw;
    o.standardise = true;
    o.lda = true;
    o.k = 3;
    return o;
}

std::string RecogniserOptions::describe() const {
    std::string s = features.name();
    switch (normalisation) {
        case HlacNormalisation::Raw: s += " raw"; break;
        case HlacNormalisation::PerPixel: s += " per-pixel"; break;
        case HlacNormalisation::PerArea: s += " per-area"; break;
        case HlacNormalisation::L2: s += " l2"; break;
    }
    if (standardise) s += " z-score";
    if (lda) s += " lda";
    s += " " + std::to_string(k) + "-NN";
    if (!restrict_to_group) s += " (all groups)";
    return s;
}

// ---------------------------------------------------------------------------------------------------
// The fitted map.

struct FeatureMap {
    bool identity = true;    // y = x (after normalisation)
    Eigen::VectorXd offset;  // subtracted first (d)
    Eigen::MatrixXd P;       // m x d

    int outDims(int d) const { return identity ? d : static_cast<int>(P.rows()); }
};

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

void checkOptions(const RecogniserOptions& o) {
    if (o.k < 1) throw InputError("recogniser: k must be >= 1, got " + std::to_string(o.k));
    if (o.features.widths.empty()) throw InputError("recogniser: the feature set has no widths");
    if (o.normalisation == HlacNormalisation::PerPixel) {
        throw InputError(
            "recogniser: per-pixel normalisation needs the image size; stored vectors are per "
            "fixed-size ROI, so use raw (equivalent) instead");
    }
}

VectorXd normalised(const std::vector<float>& raw, HlacNormalisation n) {
    VectorXd x(static_cast<Eigen::Index>(raw.size()));
    for (std::size_t i = 0; i < raw.size(); ++i) x[static_cast<Eigen::Index>(i)] = raw[i];
    if (n == HlacNormalisation::PerArea) {
        for (Eigen::Index b = 0; b + kHlac25Size <= x.size(); b += kHlac25Size) {
            const double area = x[b];
            x.segment(b, kHlac25Size) = area > 0 ? VectorXd(x.segment(b, kHlac25Size) / area)
                                                 : VectorXd::Zero(kHlac25Size);
        }
    } else if (n == HlacNormalisation::L2) {
        const double norm = x.norm();
        if (norm > 0) x /= norm;
    }
    return x;
}

// Per-class sums of (centred) vectors: enough to fit standardisation and LDA on any subset by
// subtracting the held-out part.
struct ClassStats {
    std::vector<double> n;
    std::vector<VectorXd> s;
    std::vector<MatrixXd> S;

    ClassStats(int classes, int d) : n(static_cast<std::size_t>(classes), 0.0) {
        s.assign(static_cast<std::size_t>(classes), VectorXd::Zero(d));
        S.assign(static_cast<std::size_t>(classes), MatrixXd::Zero(d, d));
    }
    void add(int c, const VectorXd& x, double sign) {
        const auto i = static_cast<std::size_t>(c);
        n[i] += sign;
        s[i] += sign * x;
        S[i].selfadjointView<Eigen::Lower>().rankUpdate(x, sign);
    }
};

// Fits the map from class statistics of vectors centred by `centre`.
FeatureMap fitMap(const RecogniserOptions& o, const ClassStats& stats, const VectorXd& centre) {
    FeatureMap map;
    if (!o.standardise && !o.lda) return map;
    const auto d = centre.size();
    double n = 0;
    VectorXd sum = VectorXd::Zero(d);
    MatrixXd sumSq = MatrixXd::Zero(d, d);
    for (std::size_t c = 0; c < stats.n.size(); ++c) {
        n += stats.n[c];
        sum += stats.s[c];
        sumSq += stats.S[c];
    }
    if (n < 1) return map;
    sumSq = sumSq.selfadjointView<Eigen::Lower>();
    const VectorXd mu = sum / n;
    VectorXd scale = VectorXd::Ones(d);
    if (o.standardise) {
        const VectorXd var = (sumSq.diagonal() / n - mu.cwiseProduct(mu)).cwiseMax(0.0);
        const double largest = std::sqrt(var.maxCoeff());
        for (Eigen::Index j = 0; j < d; ++j) {
            const double sd = std::sqrt(var[j]);
            scale[j] = sd > 1e-12 * largest && sd > 0 ? 1.0 / sd : 1.0;  // constant dimensions stay as they are
        }
    }
    map.identity = false;
    map.offset = centre + mu;
    map.P = scale.asDiagonal();

    if (o.lda) {
        MatrixXd Sw = MatrixXd::Zero(d, d), Sb = MatrixXd::Zero(d, d);
        int classes = 0;
        for (std::size_t c = 0; c < stats.n.size(); ++c) {
            if (stats.n[c] < 0.5) continue;
            ++classes;
            const VectorXd mc = stats.s[c] / stats.n[c];
            MatrixXd Sc = stats.S[c].selfadjointView<Eigen::Lower>();
            Sw += Sc - stats.n[c] * mc * mc.transpose();
            Sb += stats.n[c] * (mc - mu) * (mc - mu).transpose();
        }
        const int m = std::min<int>(classes - 1, static_cast<int>(d));
        if (m >= 1) {
            Sw = scale.asDiagonal() * Sw * scale.asDiagonal();
            Sb = scale.asDiagonal() * Sb * scale.asDiagonal();
            const double mean_diag = Sw.trace() / static_cast<double>(d);
            Sw.diagonal().array() += o.lda_ridge * (mean_diag > 0 ? mean_diag : 1.0);
            const Eigen::LLT<MatrixXd> llt(Sw);
            if (llt.info() == Eigen::Success) {
                const MatrixXd L = llt.matrixL();
                const MatrixXd A = L.triangularView<Eigen::Lower>().solve(Sb);
                MatrixXd M = L.triangularView<Eigen::Lower>().solve(A.transpose()).transpose();
                M = 0.5 * (M + M.transpose());
                const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(M);
                MatrixXd V(d, m);
                for (int i = 0; i < m; ++i) V.col(i) = eig.eigenvectors().col(d - 1 - i);
                const MatrixXd W = L.transpose().triangularView<Eigen::Upper>().solve(V);  // d x m
                map.P = W.transpose() * scale.asDiagonal();
            }
        }
    }
    return map;
}

std::vector<float> applyMap(const FeatureMap& map, const VectorXd& x) {
    std::vector<float> y;
    if (map.identity) {
        y.resize(static_cast<std::size_t>(x.size()));
        for (Eigen::Index i = 0; i < x.size(); ++i) y[static_cast<std::size_t>(i)] = static_cast<float>(x[i]);
        return y;
    }
    const VectorXd out = map.P * (x - map.offset);
    y.resize(static_cast<std::size_t>(out.size()));
    for (Eigen::Index i = 0; i < out.size(); ++i) y[static_cast<std::size_t>(i)] = static_cast<float>(out[i]);
    return y;
}

int groupTag(const RecogniserOptions& o, ApproachGroup g) {
    return o.restrict_to_group && g != ApproachGroup::None ? static_cast<int>(g) : -1;
}

// Majority vote over hits whose ids are example indices; a tie goes to the tied label met first
// (hits are nearest first).
std::optional<Recognition> vote(const std::vector<NnIndex::Hit>& hits, const std::vector<Example>& examples) {
    if (hits.empty()) return std::nullopt;
    Recognition r;
    std::map<std::string, int> count;
    for (const auto& h : hits) {
        const Example& e = examples[static_cast<std::size_t>(h.id)];
        r.neighbours.push_back({e.id, e.label, h.distance});
        ++count[e.label];
    }
    for (const auto& nb : r.neighbours) {
        if (count[nb.label] > r.votes) {
            r.votes = count[nb.label];
            r.label = nb.label;
        }
    }
    return r;
}

void checkDims(const RecogniserOptions& o, const std::vector<Example>& examples) {
    const auto d = static_cast<std::size_t>(o.features.dims());
    for (const auto& e : examples) {
        if (e.features.size() != d) {
            throw InputError("recogniser: example " + std::to_string(e.id) + " has " +
                             std::to_string(e.features.size()) + " values, " + o.features.name() + " has " +
                             std::to_string(d));
        }
    }
}

std::vector<int> classIndices(const std::vector<Example>& examples, int& classes) {
    std::map<std::string, int> index;
    for (const auto& e : examples) index.emplace(e.label, 0);
    classes = 0;
    for (auto& [label, i] : index) i = classes++;
    std::vector<int> c;
    c.reserve(examples.size());
    for (const auto& e : examples) c.push_back(index[e.label]);
    return c;
}

VectorXd meanOf(const std::vector<VectorXd>& xs, int d) {
    VectorXd m = VectorXd::Zero(d);
    for (const auto& x : xs) m += x;
    if (!xs.empty()) m /= static_cast<double>(xs.size());
    return m;
}

}  // namespace

// ---------------------------------------------------------------------------------------------------

Recogniser::Recogniser(RecogniserOptions options, std::vector<Example> examples)
    : options_(std::move(options)), examples_(std::move(examples)), map_(std::make_unique<FeatureMap>()) {
    checkOptions(options_);
    checkDims(options_, examples_);
    const int d = options_.features.dims();
    std::vector<VectorXd> xs;
    xs.reserve(examples_.size());
    for (const auto& e : examples_) xs.push_back(normalised(e.features, options_.normalisation));
    if (options_.standardise || options_.lda) {
        int classes = 0;
        const std::vector<int> cls = classIndices(examples_, classes);
        const VectorXd centre = meanOf(xs, d);
        ClassStats stats(classes, d);
        for (std::size_t i = 0; i < xs.size(); ++i) stats.add(cls[i], xs[i] - centre, 1.0);
        *map_ = fitMap(options_, stats, centre);
    }
    index_ = NnIndex(map_->outDims(d));
    index_.reserve(examples_.size());
    for (std::size_t i = 0; i < xs.size(); ++i) {
        const std::vector<float> y = applyMap(*map_, xs[i]);
        index_.add(static_cast<std::int64_t>(i), y.data(), static_cast<int>(examples_[i].group));
    }
    index_.build();
    for (std::size_t i = 0; i < examples_.size(); ++i)
        index_of_id_.emplace_back(examples_[i].id, static_cast<std::int64_t>(i));
    std::sort(index_of_id_.begin(), index_of_id_.end());
}

Recogniser::~Recogniser() = default;
Recogniser::Recogniser(Recogniser&&) noexcept = default;
Recogniser& Recogniser::operator=(Recogniser&&) noexcept = default;

int Recogniser::mappedDims() const { return index_.dims(); }

std::vector<float> Recogniser::map(const std::vector<float>& features) const {
    if (features.size() != static_cast<std::size_t>(options_.features.dims())) {
        throw InputError("recogniser: the query has " + std::to_string(features.size()) + " values, " +
                         options_.features.name() + " has " + std::to_string(options_.features.dims()));
    }
    return applyMap(*map_, normalised(features, options_.normalisation));
}

std::vector<Neighbour> Recogniser::neighbours(const std::vector<float>& features, ApproachGroup group, int k,
                                              std::int64_t exclude_id) const {
    const std::vector<float> y = map(features);
    NnIndex::Query q;
    q.k = std::max(k, 1);
    q.group = groupTag(options_, group);
    if (exclude_id >= 0) {
        const auto it = std::lower_bound(index_of_id_.begin(), index_of_id_.end(),
                                         std::make_pair(exclude_id, std::int64_t{-1}));
        if (it != index_of_id_.end() && it->first == exclude_id) q.exclude_id = it->second;
    }
    std::vector<Neighbour> out;
    for (const auto& h : index_.search(y.data(), q)) {
        const Example& e = examples_[static_cast<std::size_t>(h.id)];
        out.push_back({e.id, e.label, h.distance});
    }
    return out;
}

std::optional<Recognition> Recogniser::recognise(const std::vector<float>& features, ApproachGroup group,
                                                 std::int64_t exclude_id) const {
    const std::vector<Neighbour> nbs = neighbours(features, group, options_.k, exclude_id);
    if (nbs.empty()) return std::nullopt;
    Recognition r;
    r.neighbours = nbs;
    std::map<std::string, int> count;
    for (const auto& nb : nbs) ++count[nb.label];
    for (const auto& nb : nbs) {
        if (count[nb.label] > r.votes) {
            r.votes = count[nb.label];
            r.label = nb.label;
        }
    }
    return r;
}

// ---------------------------------------------------------------------------------------------------

std::vector<std::optional<Recognition>> crossValidate(const RecogniserOptions& options,
                                                      const std::vector<Example>& examples,
                                                      const std::vector<int>& fold,
                                                      const std::function<bool(int, int)>& progress) {
    checkOptions(options);
    checkDims(options, examples);
    if (fold.size() != examples.size()) throw InputError("crossValidate: one fold per example is needed");
    const std::size_t n = examples.size();
    const int d = options.features.dims();
    std::vector<std::optional<Recognition>> out(n);

    std::map<int, std::vector<std::size_t>> members;
    for (std::size_t i = 0; i < n; ++i) members[fold[i]].push_back(i);
    const int folds = static_cast<int>(members.size());
    const bool singletons = folds == static_cast<int>(n);
    const bool fitted = options.standardise || options.lda;

    std::vector<VectorXd> xs;
    xs.reserve(n);
    for (const auto& e : examples) xs.push_back(normalised(e.features, options.normalisation));
    int classes = 0;
    const std::vector<int> cls = classIndices(examples, classes);
    const VectorXd centre = meanOf(xs, d);
    ClassStats total(classes, d);
    if (fitted) {
        for (std::size_t i = 0; i < n; ++i) total.add(cls[i], xs[i] - centre, 1.0);
    }

    const bool honest = fitted && folds <= kHonestFoldLimit;
    const FeatureMap global = fitted && !honest ? fitMap(options, total, centre) : FeatureMap{};

    // One index over everything serves every fold when the map does not depend on the fold and
    // each fold is one example (excluded by id).
    NnIndex shared;
    if (!honest && singletons) {
        shared = NnIndex(global.outDims(d));
        for (std::size_t i = 0; i < n; ++i) {
            const auto y = applyMap(global, xs[i]);
            shared.add(static_cast<std::int64_t>(i), y.data(), static_cast<int>(examples[i].group));
        }
        shared.build();
    }

    int done = 0;
    for (const auto& [f, held] : members) {
        if (progress && !progress(done, folds)) return out;
        FeatureMap map = global;
        if (honest) {
            ClassStats train = total;
            for (const std::size_t i : held) train.add(cls[i], xs[i] - centre, -1.0);
            map = fitMap(options, train, centre);
        }
        NnIndex local;
        const NnIndex* index = &shared;
        if (honest || !singletons) {
            std::vector<char> is_held(n, 0);
            for (const std::size_t i : held) is_held[i] = 1;
            local = NnIndex(map.outDims(d));
            local.reserve(n - held.size());
            for (std::size_t i = 0; i < n; ++i) {
                if (is_held[i]) continue;
                const auto y = applyMap(map, xs[i]);
                local.add(static_cast<std::int64_t>(i), y.data(), static_cast<int>(examples[i].group));
            }
            local.build();
            index = &local;
        }
        for (const std::size_t i : held) {
            const auto y = applyMap(map, xs[i]);
            NnIndex::Query q;
            q.k = options.k;
            q.group = groupTag(options, examples[i].group);
            q.exclude_id = index == &shared ? static_cast<std::int64_t>(i) : -1;
            out[i] = vote(index->search(y.data(), q), examples);
        }
        ++done;
    }
    if (progress) progress(folds, folds);
    return out;
}

std::vector<std::optional<Recognition>> leaveOneOut(const RecogniserOptions& options,
                                                    const std::vector<Example>& examples,
                                                    const std::function<bool(int, int)>& progress) {
    std::vector<int> fold(examples.size());
    for (std::size_t i = 0; i < fold.size(); ++i) fold[i] = static_cast<int>(i);
    return crossValidate(options, examples, fold, progress);
}

}  // namespace grasp::handpose
