#pragma once

#include "panels/panel.h"

namespace grasp::studio {

/// Frame slider, play/pause and single steps. Keyboard (anywhere in the studio): space plays or
/// pauses, left/right step one frame, home/end jump to the first/last frame.
class TimelinePanel : public Panel {
public:
    std::string id() const override { return "timeline"; }
    std::string title() const override { return "Timeline"; }
    void drawContents(Document& doc) override;
};

}  // namespace grasp::studio
