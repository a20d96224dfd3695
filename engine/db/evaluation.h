// Measuring the recogniser on a database: leave-one-out, blocked cross-validation or a CSV of query
// images; the confusion matrix (CSV and a picture), per-class precision and recall, the samples whose
// neighbours disagree with their label (likely mislabelled) and near-duplicate pairs.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "db/database.h"
#include "handpose/recogniser.h"
#include "handpose/silhouette.h"

namespace grasp::db {

struct EvalOptions {
    enum class Mode {
        LeaveOneOut,  ///< each active sample against all the others
        Blocks,       ///< each label's samples (in id order) cut into `blocks` runs; one run held out at a time
        Queries,      ///< the images of `queries_csv` against the whole database
    };
    handpose::RecogniserOptions recogniser = handpose::RecogniserOptions::paper();
    Mode mode = Mode::LeaveOneOut;
    int blocks = 5;
    std::filesystem::path queries_csv;
    /// Blocks mode only: each held-out query is its sample's image damaged the way another capture
    /// session's segmentation differs (handpose::damageSilhouette, seeded by `perturb_seed` and the
    /// sample's id), so neither its near-copies nor its own clean image answer it.
    bool perturb = false;
    std::uint64_t perturb_seed = 1;
    handpose::SilhouetteDamage damage;
    /// A sample is "likely mislabelled" when at least `suspect_min_agree` of its `suspect_k` nearest
    /// neighbours (in its approach group, itself excluded) share one label different from its own.
    int suspect_k = 5;
    int suspect_min_agree = 4;
    /// Two samples are near-duplicates when their distance is at most this fraction of the median
    /// nearest-neighbour distance of the database (identical vectors always are).
    double duplicate_ratio = 0.05;
};

struct EvalPrediction {
    std::string query;            ///< "sample ID" or "FILE:LINE"
    std::int64_t sample_id = -1;  ///< the query's own id (LeaveOneOut, Blocks)
    std::string truth;
    std::optional<handpose::Recognition> recognition;  ///< no result: nothing eligible in its group
};

struct Suspect {
    std::int64_t id = -1;
    std::string label, suggested;
    int agree = 0;  ///< neighbours with the suggested label, out of EvalOptions::suspect_k
    std::vector<handpose::Neighbour> neighbours;
};

struct DuplicatePair {
    std::int64_t a = -1, b = -1;  ///< a < b
    std::string label_a, label_b;
    double distance = 0.0;
};

struct EvalReport {
    std::string method;                       ///< RecogniserOptions::describe()
    std::string mode;                         ///< "leave-one-out", "blocks(5)", "queries FILE"
    std::vector<std::string> labels;          ///< rows and columns of `confusion`, natural order
    std::vector<std::vector<int>> confusion;  ///< [truth][predicted]; one extra last column: no result
    int total = 0, correct = 0, no_result = 0;
    std::vector<EvalPrediction> predictions;
    std::vector<Suspect> suspects;          ///< strongest disagreement first
    std::vector<DuplicatePair> duplicates;  ///< closest first
    double median_nn_distance = 0.0;        ///< of the database, in the recogniser's space

    double accuracy() const { return total > 0 ? static_cast<double>(correct) / total : 0.0; }
};

/// Runs the evaluation. Throws grasp::InputError for a bad query CSV. A database with no active
/// sample gives total = 0 (the CLI reports "no result").
EvalReport evaluate(Database& db, const EvalOptions& options, const ProgressFn& progress = {});
/// Blocks mode with each held-out query damaged (EvalOptions::perturb): `images[i]` is the stored
/// image of `examples[i]`.
EvalReport evaluateDamaged(const std::vector<handpose::Example>& examples, const std::vector<cv::Mat>& images,
                           const EvalOptions& options, const ProgressFn& progress = {});
/// The same over examples taken from the database before (Database::examples with
/// options.recogniser.features): touches no database, so it can run off the thread that owns it.
/// A progress callback returning false stops the cross-validation early (the report is then partial).
EvalReport evaluateExamples(const std::vector<handpose::Example>& examples, const EvalOptions& options,
                            const ProgressFn& progress = {});

/// Writes confusion.csv, confusion.png, per_class.csv, predictions.csv, mislabelled.csv and
/// duplicates.csv into `dir` (created); returns the paths. Throws grasp::InputError when it cannot.
std::vector<std::filesystem::path> writeEvalReport(const EvalReport& report, const std::filesystem::path& dir);

/// The confusion matrix as a picture (CV_8UC3): rows = true label, columns = predicted, cells shaded
/// by the fraction of their row and holding their count.
cv::Mat drawConfusionMatrix(const EvalReport& report);

/// Labels in natural order: numbers by value, then text.
bool naturalLess(const std::string& a, const std::string& b);

}  // namespace grasp::db
