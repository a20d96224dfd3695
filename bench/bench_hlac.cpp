// HLAC extraction speed on a hand-sized silhouette. The recogniser runs it once per frame (r = 1) or
// three times (r = 1, 2, 3), so it must stay far below a frame time. BENCHMARK_MAIN lives elsewhere.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "handpose/hlac.h"

namespace {

// A 64x64 crop like the stes-gestures silhouettes: a tilted filled ellipse (palm) with a thin bar
// (forearm) running off the bottom edge, so both border rules see a border crossing.
cv::Mat handLikeSilhouette() {
    cv::Mat img = cv::Mat::zeros(64, 64, CV_8UC1);
    cv::ellipse(img, cv::Point(32, 26), cv::Size(17, 22), 15.0, 0.0, 360.0, cv::Scalar(255), cv::FILLED);
    cv::rectangle(img, cv::Rect(26, 40, 14, 24), cv::Scalar(255), cv::FILLED);
    return img;
}

void BM_Hlac25_64x64(benchmark::State& state) {
    const cv::Mat img = handLikeSilhouette();
    const grasp::handpose::HlacOptions options{1, grasp::handpose::HlacBorder::Valid};
    for (auto _ : state) {
        auto counts = grasp::handpose::hlac25Counts(img, options);
        benchmark::DoNotOptimize(counts);
    }
    state.SetItemsProcessed(state.iterations());  // images
}
BENCHMARK(BM_Hlac25_64x64);

void BM_Hlac25_r123(benchmark::State& state) {
    const cv::Mat img = handLikeSilhouette();
    const std::vector<int> widths = {1, 2, 3};
    for (auto _ : state) {
        auto features = grasp::handpose::hlacFeatures(img, widths, grasp::handpose::HlacBorder::Valid,
                                                      grasp::handpose::HlacNormalisation::Raw);
        benchmark::DoNotOptimize(features.data());
    }
    state.SetItemsProcessed(state.iterations());  // images (75 features each)
}
BENCHMARK(BM_Hlac25_r123);

}  // namespace
