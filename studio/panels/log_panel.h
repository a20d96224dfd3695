#pragma once

#include "app/log_buffer.h"
#include "panels/panel.h"

namespace grasp::studio {

/// What the studio did, newest last; errors in red, warnings in yellow.
class LogPanel : public Panel {
public:
    std::string id() const override { return "log"; }
    std::string title() const override { return "Log"; }
    explicit LogPanel(const LogBuffer& log) : log_(log) {}
    void drawContents() override;

private:
    const LogBuffer& log_;
    size_t seen_lines_ = 0;
};

}  // namespace grasp::studio
