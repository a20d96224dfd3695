// The studio's user interface for one frame: the fixed layout of panels over the Document, and the
// keyboard shortcuts. The window and the headless runner both drive it, so a headless screenshot
// shows exactly what the window would.
#pragma once

#include <memory>
#include <vector>

#include "app/document.h"
#include "panels/panel.h"
#include "view/scene_view.h"

namespace grasp::studio {

class StudioUi {
public:
    /// Needs a current GL context and an ImGui context.
    explicit StudioUi(Document& doc);
    /// Builds the UI for one frame, between ImGui::NewFrame() and ImGui::Render(). Any InputError an
    /// action throws is caught here and shown in the log.
    void drawFrame();
    const SceneView& sceneView() const { return *scene_view_; }
    SceneView& sceneView() { return *scene_view_; }
    /// The layout rectangle of panel `id` for a display of the current size; w = 0 if unknown.
    PanelRect layoutOf(const std::string& id) const;
    /// The ids of the panels, in layout order.
    std::vector<std::string> panelIds() const;
    /// "3d", "observation" or "database": the workspace tab shown last frame.
    const std::string& activeWorkspaceTab() const { return active_workspace_tab_; }
    /// "info", "mapping" or "dispatch": the side column's tab shown last frame.
    const std::string& activeSideTab() const { return active_side_tab_; }

private:
    void handleShortcuts();
    /// Every shortcut and mouse gesture, over the window until F1 or Esc closes it.
    void drawHelp();
    /// One window at panel `layout_id`'s place holding the panels `member` accepts as tabs.
    void drawTabs(const std::string& layout_id, const char* window_name, bool (*member)(const std::string&),
                  std::string& active, bool compact);

    Document& doc_;
    std::unique_ptr<SceneView> scene_view_;
    std::vector<std::unique_ptr<Panel>> panels_;
    std::string active_workspace_tab_ = "3d";
    std::string active_side_tab_ = "info";
};

}  // namespace grasp::studio
