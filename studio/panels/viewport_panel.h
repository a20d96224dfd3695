#pragma once

#include "panels/panel.h"
#include "view/scene_view.h"

namespace grasp::studio {

/// The 3D review view: the scene view's framebuffer shown as an image, with orbit-camera controls
/// (left drag: orbit, right or middle drag: pan, wheel: zoom), and the mapped grasp's point labels.
class ViewportPanel : public Panel {
public:
    /// The 3D review shows the whole document: the frame, the observation, the grasp and the robot.
    ViewportPanel(SceneView& view, Document& doc) : view_(view), doc_(doc) {}
    std::string id() const override { return "3d"; }
    std::string title() const override { return "3D view"; }
    void drawContents() override;

private:
    /// C1, C2, A and T written beside their points (the 3D view's framebuffer has no text).
    void drawGraspLabels() const;

    SceneView& view_;
    Document& doc_;
};

}  // namespace grasp::studio
