// perception/pixel_grid against OpenCV's own transforms on random masks: the same blobs as
// cv::connectedComponents (up to the numbering, which ours fixes to the scan order of each blob's
// first pixel), and the same L1 distances and nearest seeds, ties included, as cv::distanceTransform
// with pixel labels.
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "perception/pixel_grid.h"

using namespace grasp::perception;

namespace {

cv::Mat randomMask(std::mt19937& rng, int rows, int cols, double fill) {
    cv::Mat noise(rows, cols, CV_8UC1);
    cv::randu(noise, 0, 256);
    cv::Mat mask = noise < fill * 256;
    // Some solid shapes too, so that blobs are large and winding, not only speckle.
    std::uniform_int_distribution<int> u(0, cols - 1), v(0, rows - 1);
    for (int i = 0; i < 4; ++i) cv::circle(mask, {u(rng), v(rng)}, 3 + u(rng) % 12, 255, -1);
    return mask;
}

}  // namespace

TEST(PixelGrid, BlobsAreOpenCvsBlobsNumberedInScanOrder) {
    std::mt19937 rng(7);
    BlobLabeller labeller;
    for (int trial = 0; trial < 200; ++trial) {
        const int rows = 1 + trial % 37, cols = 1 + (trial * 7) % 53;
        const cv::Mat big = randomMask(rng, rows + 4, cols + 6, 0.2 + 0.3 * (trial % 3));
        const cv::Mat mask = big(cv::Rect(3, 2, cols, rows));  // a view, as the observer passes
        cv::Mat cv_labels;
        const int cv_count = cv::connectedComponents(mask, cv_labels, 8, CV_32S);
        ASSERT_EQ(labeller.label(mask), cv_count) << "trial " << trial;
        std::vector<int> ours_of_cv(cv_count, -1);
        int next_new = 1;
        for (int y = 0; y < rows; ++y)
            for (int x = 0; x < cols; ++x) {
                const int theirs = cv_labels.at<int>(y, x), ours = labeller.at(x, y);
                ASSERT_EQ(theirs == 0, ours == 0);
                if (!theirs) continue;
                if (ours_of_cv[theirs] < 0) {
                    ASSERT_EQ(ours, next_new++) << "numbered in scan order, trial " << trial;
                    ours_of_cv[theirs] = ours;
                }
                ASSERT_EQ(ours_of_cv[theirs], ours) << "one blob each way, trial " << trial;
            }
    }
}

TEST(PixelGrid, NearestSeedIsOpenCvsNearestSeedWithItsL1Distance) {
    std::mt19937 rng(11);
    NearestSeed nearest;
    const int image_width = 80;
    for (int trial = 0; trial < 200; ++trial) {
        const cv::Rect box(5 + trial % 9, 3 + trial % 5, 1 + trial % 61, 1 + (trial * 13) % 47);
        const cv::Mat seeds = randomMask(rng, box.height, box.width, 0.01 + 0.1 * (trial % 4));
        std::vector<int> seed_pixels;
        for (int y = 0; y < box.height; ++y)
            for (int x = 0; x < box.width; ++x)
                if (seeds.at<std::uint8_t>(y, x)) seed_pixels.push_back((y + box.y) * image_width + x + box.x);
        if (seed_pixels.empty()) continue;
        // Each seed's value is its own index + 1, so the carried value says which seed it was.
        nearest.compute(box, image_width, seed_pixels, [&](int p) {
            return static_cast<std::uint16_t>(std::lower_bound(seed_pixels.begin(), seed_pixels.end(), p) -
                                              seed_pixels.begin() + 1);
        });
        // OpenCV's labels number the seeds in scan order from 1, as the values above do.
        cv::Mat distance, labels;
        cv::distanceTransform(seeds == 0, distance, labels, cv::DIST_L1, 3, cv::DIST_LABEL_PIXEL);
        for (int y = 0; y < box.height; ++y)
            for (int x = 0; x < box.width; ++x) {
                const int u = x + box.x, v = y + box.y;
                ASSERT_EQ(nearest.distance(u, v), static_cast<int>(distance.at<float>(y, x))) << "trial " << trial;
                const int seed = seed_pixels[nearest.value(u, v) - 1];
                const int su = seed % image_width, sv = seed / image_width;
                ASSERT_EQ(std::abs(su - u) + std::abs(sv - v), nearest.distance(u, v))
                    << "the carried seed is that near";
                ASSERT_EQ(nearest.value(u, v), labels.at<int>(y, x)) << "OpenCV's seed among equals, trial " << trial;
            }
    }
}
