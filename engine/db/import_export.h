// Bringing labelled images into the database and taking them out again.
//
// The CSV format (import, export, eval --queries): a header row naming the columns `path`, `label` and
// optionally `group` (x, y, z or none; empty = none); other columns are ignored. Paths are relative to
// the CSV file's folder (or absolute). Images are binary PNG or PGM (0 = background, one other value
// = hand); colour images are refused until skin filtering exists.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "db/database.h"

namespace grasp::db {

/// The feature sets computed at import: those of the paper and best recognisers.
std::vector<handpose::FeatureSet> defaultFeatureSets();

/// One row of an image CSV, loaded.
struct LabelledImage {
    std::string where;  ///< "FILE:LINE"
    std::string path;   ///< absolute path of the image
    std::string label;
    handpose::ApproachGroup group = handpose::ApproachGroup::None;
    cv::Mat binary;  ///< CV_8UC1, 0 / 255
};

/// Reads and checks every row and image of an image CSV. Throws grasp::InputError naming the CSV
/// file and line of the first bad row (missing column, empty label, bad group, unreadable or
/// non-binary image). `progress` is told per row.
std::vector<LabelledImage> readImageCsv(const std::filesystem::path& csv, const ProgressFn& progress = {});

struct ImportResult {
    int count = 0;
    std::int64_t first_id = -1, last_id = -1;
};

/// Imports an image CSV as one transaction: every row is read and checked first, then all are
/// written at once; a bad row throws (naming FILE:LINE) and leaves the database unchanged.
ImportResult importCsv(Database& db, const std::filesystem::path& csv, const ProgressFn& reading = {},
                       const ProgressFn& writing = {});

struct ExportResult {
    int count = 0;
    std::filesystem::path csv;  ///< DIR/samples.csv
};

/// Writes DIR/images/<id>.png (8-bit, 0 / 255) and DIR/samples.csv (path,label,group,id,status,source),
/// which `import --csv` reads back. Only active samples unless `include_rejected`. Throws
/// grasp::InputError when DIR exists and is not empty, or cannot be written.
ExportResult exportDatabase(Database& db, const std::filesystem::path& dir, bool include_rejected = false,
                            const ProgressFn& progress = {});

}  // namespace grasp::db
