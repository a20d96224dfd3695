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
    /// "3d" or "database": the workspace tab shown last frame.
    const std::string& activeWorkspaceTab() const { return active_workspace_tab_; }

private:
    void handleShortcuts();

    Document& doc_;
    std::unique_ptr<SceneView> scene_view_;
    std::vector<std::unique_ptr<Panel>> panels_;
    std::string active_workspace_tab_ = "3d";
};

}  // namespace grasp::studio
