#pragma once

#include "app/observation_session.h"
#include "app/playback_session.h"
#include "panels/panel.h"

namespace grasp::studio {

/// Frame slider, play/pause and single steps. Keyboard (anywhere in the studio): space plays or
/// pauses, left/right step one frame, home/end jump to the first/last frame.
class TimelinePanel : public Panel {
public:
    std::string id() const override { return "timeline"; }
    std::string title() const override { return "Timeline"; }
    TimelinePanel(PlaybackSession& playback, const ObservationSession& observation)
        : playback_(playback), observation_(observation) {}
    void drawContents() override;

private:
    PlaybackSession& playback_;
    const ObservationSession& observation_;
};

}  // namespace grasp::studio
