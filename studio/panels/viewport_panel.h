#pragma once

#include "panels/panel.h"
#include "view/scene_view.h"

namespace grasp::studio {

/// The 3D review view: the scene view's framebuffer shown as an image, with orbit-camera controls
/// (left drag: orbit, right or middle drag: pan, wheel: zoom).
class ViewportPanel : public Panel {
public:
    explicit ViewportPanel(SceneView& view) : view_(view) {}
    std::string id() const override { return "3d"; }
    std::string title() const override { return "3D view"; }
    void drawContents(Document& doc) override;

private:
    SceneView& view_;
};

}  // namespace grasp::studio
