#pragma once

#include "panels/panel.h"
#include "view/scene_view.h"

namespace grasp::studio {

/// The 3D review view: the scene view's framebuffer shown as an image, with orbit-camera controls
/// (left drag: orbit, right or middle drag: pan, wheel: zoom), and the mapped grasp's point labels.
class ViewportPanel : public Panel {
public:
    explicit ViewportPanel(SceneView& view) : view_(view) {}
    std::string id() const override { return "3d"; }
    std::string title() const override { return "3D view"; }
    void drawContents(Document& doc) override;

private:
    /// C1, C2, A and T written beside their points (the 3D view's framebuffer has no text).
    void drawGraspLabels(const Document& doc) const;

    SceneView& view_;
};

}  // namespace grasp::studio
