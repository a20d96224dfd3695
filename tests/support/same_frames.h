// Two recordings hold the same frames, pixel for pixel (importers and capture against their source).
#pragma once

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "rgbd/recording.h"

namespace grasp::test {

inline void expectSameFrames(const rgbd::RecordingReader& a, const rgbd::RecordingReader& b) {
    ASSERT_EQ(a.frameCount(), b.frameCount());
    for (int i = 0; i < a.frameCount(); ++i) {
        const rgbd::RgbdFrame fa = a.readFrame(i), fb = b.readFrame(i);
        EXPECT_EQ(cv::norm(fa.color, fb.color, cv::NORM_INF), 0.0) << "colour of frame " << i;
        EXPECT_EQ(cv::norm(fa.depth_mm, fb.depth_mm, cv::NORM_INF), 0.0) << "depth of frame " << i;
    }
}

}  // namespace grasp::test
