#include "support/golden_image.h"

#include <cstdlib>
#include <filesystem>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace fs = std::filesystem;

namespace grasp::test {

std::string testOutputDir(const std::string& sub) {
    const fs::path dir = fs::path(GRASP_TEST_OUTPUT_DIR) / sub;
    fs::create_directories(dir);
    return dir.string();
}

std::string sharedDataDir() {
    if (const char* env = std::getenv("GRASP_SHARED_DATA")) return env;
    return GRASP_SHARED_DATA_DIR;
}

GoldenResult compareWithGolden(const cv::Mat& actual, const std::string& suite, const std::string& name,
                               const GoldenOptions& options) {
    GoldenResult result;
    std::ostringstream report;
    const fs::path golden_path = fs::path(GRASP_GOLDEN_DIR) / suite / (name + ".png");
    const fs::path out_dir = testOutputDir("golden/" + suite);
    const fs::path actual_path = out_dir / (name + ".actual.png");
    const fs::path diff_path = out_dir / (name + ".diff.png");
    cv::imwrite(actual_path.string(), actual);

    // Cheap guards first: right type, not blank.
    if (actual.empty() || actual.type() != CV_8UC3) {
        result.report = "actual image is empty or not 8-bit colour";
        return result;
    }
    cv::Scalar mean, stddev;
    cv::meanStdDev(actual.reshape(1), mean, stddev);
    if (stddev[0] < 1.0) {
        result.report = "actual image is blank (channel std dev " + std::to_string(stddev[0]) + "); see " +
                        actual_path.string();
        return result;
    }

    const char* update = std::getenv("GRASP_UPDATE_GOLDENS");
    if (update && std::string(update) == "1") {
        fs::create_directories(golden_path.parent_path());
        cv::imwrite(golden_path.string(), actual);
        result.passed = true;
        result.report = "golden updated: " + golden_path.string();
        return result;
    }
    const cv::Mat golden = cv::imread(golden_path.string(), cv::IMREAD_COLOR);
    if (golden.empty()) {
        result.report = "golden " + golden_path.string() + " is missing; actual written to " + actual_path.string() +
                        " (set GRASP_UPDATE_GOLDENS=1 to accept it)";
        return result;
    }
    if (golden.size() != actual.size()) {
        report << "size differs: golden " << golden.cols << "x" << golden.rows << ", actual " << actual.cols << "x"
               << actual.rows << "; actual " << actual_path.string();
        result.report = report.str();
        return result;
    }
    cv::Mat diff;
    cv::absdiff(actual, golden, diff);
    double max_diff = 0;
    cv::minMaxLoc(diff.reshape(1), nullptr, &max_diff);
    const cv::Mat within = diff.reshape(1) <= options.tolerance;
    const double fraction = cv::countNonZero(within) / double(diff.total() * diff.channels());
    // Amplified so small differences are visible to the maintainer reading a failure.
    cv::Mat diff_vis;
    diff.convertTo(diff_vis, CV_8UC3, 8.0);
    cv::imwrite(diff_path.string(), diff_vis);

    result.passed = fraction >= options.min_fraction;
    report << "channels within " << options.tolerance << ": " << fraction * 100.0 << " % (required "
           << options.min_fraction * 100.0 << " %), largest difference " << max_diff << "; golden "
           << golden_path.string() << ", actual " << actual_path.string() << ", diff " << diff_path.string();
    result.report = report.str();
    return result;
}

}  // namespace grasp::test
