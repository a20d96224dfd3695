#pragma once

#include "panels/panel.h"

namespace grasp::studio {

/// The project's recordings (click to open) and the open recording's and frame's facts.
class InfoPanel : public Panel {
public:
    std::string id() const override { return "info"; }
    std::string title() const override { return "Recording"; }
    void drawContents(Document& doc) override;
};

}  // namespace grasp::studio
