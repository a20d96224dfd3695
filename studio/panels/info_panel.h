#pragma once

#include <cstdint>

#include "panels/panel.h"

namespace grasp::studio {

class Document;

/// The project's recordings (click to open) and the open recording's and frame's facts.
class InfoPanel : public Panel {
public:
    std::string id() const override { return "info"; }
    std::string title() const override { return "Recording"; }
    explicit InfoPanel(Document& doc) : doc_(doc) {}  ///< the project (its recordings open from here) and the playback
    void drawContents() override;

private:
    Document& doc_;
    // The frame's depth coverage, counted once per frame rather than once per UI frame.
    std::uint64_t facts_revision_ = ~std::uint64_t{0};
    int valid_depth_ = 0;
    std::uint16_t depth_lo_mm_ = 0, depth_hi_mm_ = 0;
};

}  // namespace grasp::studio
