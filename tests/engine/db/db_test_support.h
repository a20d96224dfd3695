// Helpers of the database tests: the real stes-gestures silhouettes as an import CSV, synthetic
// binary images, and direct SQL on a database file.
#pragma once

#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "db/csv.h"
#include "db/database.h"
#include "support/golden_image.h"

namespace grasp::test {

/// The stes-gestures folder, or the reason it cannot be used (for GTEST_SKIP).
inline std::optional<std::filesystem::path> stesGesturesDir(std::string& why_not) {
    const std::filesystem::path dir = std::filesystem::path(sharedDataDir()) / "stes-gestures";
    if (!std::filesystem::exists(dir / "labels.csv")) {
        why_not = "real data not found: " + (dir / "labels.csv").string() +
                  " is missing (set GRASP_SHARED_DATA to the shared/data folder)";
        return std::nullopt;
    }
    return dir;
}

/// Writes an import CSV (path,label) of the 700 stes-gestures images, label = class name, paths
/// absolute; rows in labels.csv order. Returns its path.
inline std::filesystem::path writeStesImportCsv(const std::filesystem::path& stes,
                                                const std::filesystem::path& out_dir) {
    const db::CsvTable labels = db::readCsv(stes / "labels.csv");
    const auto file = labels.column("pgm_file");
    const auto cls = labels.column("class");
    EXPECT_TRUE(file && cls) << "labels.csv lacks pgm_file or class";
    const std::filesystem::path csv = out_dir / "stes_import.csv";
    std::ofstream out(csv);
    out << "path,label\n";
    for (const auto& row : labels.rows)
        out << (stes / row.fields.at(*file)).string() << "," << row.fields.at(*cls) << "\n";
    return csv;
}

/// A random blob-like binary image (0 / 255): an ellipse plus a bar, varied by `seed`.
inline cv::Mat syntheticSilhouette(unsigned seed, int size = 64) {
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> u(0, 1000);
    cv::Mat img = cv::Mat::zeros(size, size, CV_8UC1);
    const int cx = size / 2 + u(rng) % 9 - 4, cy = size / 2 + u(rng) % 9 - 4;
    cv::ellipse(img, {cx, cy}, {8 + u(rng) % 12, 8 + u(rng) % 14}, u(rng) % 180, 0, 360, cv::Scalar(255), cv::FILLED);
    cv::rectangle(img, cv::Rect(cx - 3, cy, 4 + u(rng) % 6, size / 2 - 4), cv::Scalar(255), cv::FILLED);
    return img;
}

/// Writes `n` synthetic PNGs into dir/images and an import CSV (path relative to the CSV, label =
/// "class<i % classes>", group cycling x/y/z/none when `groups`). Returns the CSV path.
inline std::filesystem::path writeSyntheticImportCsv(const std::filesystem::path& dir, int n, int classes = 3,
                                                     bool groups = false, const std::string& name = "import.csv") {
    std::filesystem::create_directories(dir / "images");
    const std::filesystem::path csv = dir / name;
    std::ofstream out(csv);
    out << (groups ? "path,label,group\n" : "path,label\n");
    const char* group_names[] = {"x", "y", "z", "none"};
    for (int i = 0; i < n; ++i) {
        const std::string file = "images/" + name + "_" + std::to_string(i) + ".png";
        cv::imwrite((dir / file).string(), syntheticSilhouette(static_cast<unsigned>(i) * 7919u + 13u));
        out << file << ",class" << i % classes;
        if (groups) out << "," << group_names[i % 4];
        out << "\n";
    }
    return csv;
}

/// One integer from a SQL query on the database (first column of the first row).
inline std::int64_t sqlInteger(db::Database& database, const std::string& sql) {
    db::Statement s = database.connection().prepare(sql);
    return s.step() ? s.integer(0) : -1;
}

inline std::string sqlText(db::Database& database, const std::string& sql) {
    db::Statement s = database.connection().prepare(sql);
    return s.step() ? s.text(0) : std::string();
}

}  // namespace grasp::test
