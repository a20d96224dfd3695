// The closest hand-object distance per frame, as measured (and, for a synthetic recording, as the
// truth has it, and as the recognised type's hand model has it), against the threshold that ended
// the approach: what the operator looks at before naming the approach end by hand. Drawn in the
// Observation tab and, small, under the timeline; a click goes to that frame.
#pragma once

#include <imgui.h>

#include "app/observation_session.h"
#include "app/playback_session.h"

namespace grasp::studio {

inline constexpr ImU32 kMeasuredColour = IM_COL32(90, 170, 255, 255);
inline constexpr ImU32 kTruthColour = IM_COL32(170, 170, 170, 255);
inline constexpr ImU32 kThresholdColour = IM_COL32(80, 240, 100, 255);
inline constexpr ImU32 kModelColour = IM_COL32(240, 200, 60, 255);

/// The plot across the window's width, `height` pixels tall, 0..10 cm; `grid_labels` writes the
/// centimetres on its grid lines. Hovering tells the frame's figures; a click goes to the frame.
void drawDistancePlot(PlaybackSession& playback, const ObservationSession& observation,
                      const perception::Observation& o, float height, bool grid_labels);

}  // namespace grasp::studio
