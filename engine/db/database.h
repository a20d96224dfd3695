// The hand-pose database: one SQLite file holding labelled binary hand images (ROIs), their HLAC
// vectors per feature set, and the history of label changes that undo and redo walk. The schema is
// documented in docs/database.md (readable with the sqlite3 CLI); its version is PRAGMA user_version.
//
// Every change is one transaction (Connection::writeTransaction): a crash or SIGKILL leaves either the
// whole change or none of it, and two processes writing at once wait for each other instead of failing.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "db/sqlite.h"
#include "handpose/feature_set.h"
#include "handpose/recogniser.h"

namespace grasp::db {

/// The schema version this build writes (PRAGMA user_version); docs/database.md states the same.
inline constexpr int kSchemaVersion = 1;
/// PRAGMA application_id of our files ('GRSP'), so another program's SQLite file is refused clearly.
inline constexpr std::int32_t kApplicationId = 0x47525350;

/// done/total progress; returning false is ignored here (writes are not cancellable halfway).
using ProgressFn = std::function<bool(int done, int total)>;

enum class SampleStatus { Active, Rejected };
std::string statusName(SampleStatus status);  ///< "active", "rejected"
/// Throws grasp::InputError for anything but "active" / "rejected".
SampleStatus parseStatus(const std::string& text);

/// Where a sample's image came from: an imported image file, or a ROI of a recording's frame
/// (filled by `import --recording` and `seed`; the ROI is in colour-image pixels).
struct SampleSource {
    enum class Kind { File, Recording };
    Kind kind = Kind::File;
    std::string file;       ///< Kind::File: the image's absolute path at import time
    std::string recording;  ///< Kind::Recording: the recording folder
    int frame = -1;         ///< Kind::Recording: frame index
    cv::Rect roi;           ///< Kind::Recording: ROI in the colour image, pixels

    static SampleSource fromFile(const std::string& path);
    static SampleSource fromRecording(const std::string& recording, int frame, const cv::Rect& roi);
    std::string describe() const;  ///< the path, or "REC#frame@x,y,wxh"
};

/// What addSamples() stores.
struct NewSample {
    std::string label;
    handpose::ApproachGroup group = handpose::ApproachGroup::None;
    SampleSource source;
    cv::Mat binary;  ///< CV_8UC1, nonzero = hand
};

struct Sample {
    std::int64_t id = -1;
    std::string label;
    handpose::ApproachGroup group = handpose::ApproachGroup::None;
    SampleStatus status = SampleStatus::Active;
    SampleSource source;
    int width = 0, height = 0;           ///< of the binary image, pixels
    std::string created_at, updated_at;  ///< ISO 8601 UTC, e.g. 2024-05-01T12:00:00.000Z
};

struct SampleFilter {
    std::optional<std::string> label;
    std::optional<SampleStatus> status;
    std::optional<handpose::ApproachGroup> group;
};

/// One row of label_history.
struct LabelChange {
    std::int64_t history_id = 0;  ///< 0: nothing changed (the label was already that)
    std::int64_t sample_id = -1;
    std::string old_label, new_label, who, at;
    std::string state;  ///< "done", "undone" or "dropped" (undone, then superseded by a new change)
};

class Database {
public:
    /// Creates a new database file with the current schema. Throws grasp::InputError when the file
    /// exists already or cannot be created.
    static Database create(const std::filesystem::path& path, SqliteOptions options = {});
    /// Opens an existing database and migrates it to kSchemaVersion. Throws grasp::InputError when
    /// the file is missing, not one of ours, or from a newer build.
    static Database open(const std::filesystem::path& path, SqliteOptions options = {});

    Connection& connection() { return connection_; }
    const std::filesystem::path& path() const { return connection_.path(); }
    int schemaVersion();

    /// Stores the samples and their vectors for `feature_sets` in one transaction; returns their ids
    /// in order. Throws grasp::InputError (nothing stored) when a label is empty or an image is not
    /// CV_8UC1. `progress` is told per sample written.
    std::vector<std::int64_t> addSamples(const std::vector<NewSample>& samples,
                                         const std::vector<handpose::FeatureSet>& feature_sets,
                                         const ProgressFn& progress = {});

    std::vector<Sample> samples(const SampleFilter& filter = {});
    /// No result when there is no such sample.
    std::optional<Sample> sample(std::int64_t id);
    /// The stored binary image (0 / 255). Throws grasp::InputError when the id does not exist.
    cv::Mat image(std::int64_t id);

    /// Sets the label, recording old/new/who/when in label_history and dropping the redo list.
    /// Returns history_id 0 when the label was already `label`. Throws for an unknown id or an
    /// empty label.
    LabelChange relabel(std::int64_t id, const std::string& label, const std::string& who);
    /// Soft removal and its inverse. Returns false when the sample already had that status.
    bool setStatus(std::int64_t id, SampleStatus status);

    /// Reverts the latest label change still in effect (any sample); no result when there is none.
    std::optional<LabelChange> undo();
    /// Re-applies the most recently undone change; no result when there is none.
    std::optional<LabelChange> redo();
    /// Label changes, oldest first (of one sample when `sample_id` is given).
    std::vector<LabelChange> history(std::optional<std::int64_t> sample_id = std::nullopt);

    /// Computes the vectors of `set` that are missing or were computed by another algorithm version,
    /// in one transaction; returns how many were computed.
    int ensureFeatures(const handpose::FeatureSet& set, const ProgressFn& progress = {});
    /// Examples for the recogniser: samples of `status` with their vectors of `set` (computed first
    /// when missing), ordered by id.
    std::vector<handpose::Example> examples(const handpose::FeatureSet& set,
                                            SampleStatus status = SampleStatus::Active);

    /// PRAGMA integrity_check: "ok" or the problems found.
    std::string integrityCheck();

private:
    explicit Database(Connection connection) : connection_(std::move(connection)) {}
    void configure();
    void migrate();
    void requireSample(std::int64_t id);

    Connection connection_;
};

/// One step of the schema: migrations()[i] takes user_version i to i + 1.
struct Migration {
    int to_version;
    const char* description;
    void (*apply)(Connection&);
};
const std::vector<Migration>& migrations();

/// The image as stored: a 1-bit PNG (decoded back as 0 / 255).
std::vector<unsigned char> encodeBinaryPng(const cv::Mat& binary);
cv::Mat decodeBinaryPng(const std::vector<unsigned char>& png, const std::string& where);

}  // namespace grasp::db
