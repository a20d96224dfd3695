#pragma once

#include "panels/panel.h"

namespace grasp::studio {

/// What the studio did, newest last; errors in red, warnings in yellow.
class LogPanel : public Panel {
public:
    std::string id() const override { return "log"; }
    std::string title() const override { return "Log"; }
    void drawContents(Document& doc) override;

private:
    size_t seen_lines_ = 0;
};

}  // namespace grasp::studio
