// A panel: one window of the studio's fixed layout. Each panel is given the parts of the document
// (its sessions) it works on when it is made, and holds only its own display state.
#pragma once

#include <string>

namespace grasp::studio {


/// Where the layout puts a panel, in pixels from the top-left of the window.
struct PanelRect {
    float x = 0, y = 0, w = 0, h = 0;
};

class Panel {
public:
    virtual ~Panel() = default;
    /// The short id scripts use to select the panel ("3d", "timeline", "info", "log").
    virtual std::string id() const = 0;
    /// The window title.
    virtual std::string title() const = 0;
    /// Draws the panel's contents inside an already begun ImGui window.
    virtual void drawContents() = 0;
};

}  // namespace grasp::studio
