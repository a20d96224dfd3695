// A contact sheet a person can check the synthetic hand against: the nine pre-grasp poses and the
// paper's eleven object/type cases in their final grasps, labelled.
#pragma once

#include <opencv2/core.hpp>

namespace grasp::synth {

/// Renders the sheet (8-bit BGR). Needs a current GL context.
cv::Mat renderContactSheet(int tile_width = 320, int tile_height = 240);

}  // namespace grasp::synth
