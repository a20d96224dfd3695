// Golden-image comparison for render and UI tests (style.md, rule 10): per-channel tolerance with a
// conformity fraction; the actual image and a diff are always written to the output folder; goldens
// change only when GRASP_UPDATE_GOLDENS=1 is set.
#pragma once

#include <string>

#include <opencv2/core.hpp>

namespace grasp::test {

struct GoldenResult {
    bool passed = false;
    std::string report;  ///< observed against required figures, largest difference, file paths
};

struct GoldenOptions {
    int tolerance = 2;            ///< per-channel absolute difference allowed
    double min_fraction = 0.995;  ///< fraction of channels that must be within tolerance
};

/// Compares `actual` (CV_8UC3) with tests/golden/<suite>/<name>.png.
GoldenResult compareWithGolden(const cv::Mat& actual, const std::string& suite, const std::string& name,
                               const GoldenOptions& options = {});

/// Where tests write their outputs (build/test-output/<sub>), created on demand.
std::string testOutputDir(const std::string& sub);

/// The shared data folder (../shared/data beside the repository, or $GRASP_SHARED_DATA).
std::string sharedDataDir();

}  // namespace grasp::test
