// Draws the document's 3D scene (the frame's coloured cloud in W, the ground grid, W's and the
// camera's triads, the work area, the observation's overlays, the mapped grasp's overlays and HIRO
// posed along the plan) with the engine's renderer. The 3D panel shows its framebuffer;
// headless screenshots of the 3D view read the same framebuffer back.
#pragma once

#include <cstdint>
#include <memory>

#include "app/document.h"
#include "render/renderer.h"

namespace grasp::studio {

struct SceneViewOptions {
    float point_size_px = 2.0f;
    bool show_grid = true;
    bool show_work_area = true;
    bool show_frames = true;  ///< W's origin and the camera's pose as triads
    /// The mapped grasp: fitted approach line, C1 and C2, approach and target triads, the gripper
    /// at the target opened to the grasp width.
    bool show_mapping = true;
    bool show_robot = true;  ///< HIRO at the plan's playback time (the other arm at its init pose)
    /// The table sweep's map on the table top: a tile per grid position, green where every turn
    /// held, amber some, red none.
    bool show_reachability = true;
};

class SceneView {
public:
    /// Needs a current GL context.
    SceneView();
    /// Renders the scene at width x height pixels through the document's orbit camera.
    void render(const Document& doc, int width, int height);
    const render::Renderer& renderer() const { return *renderer_; }
    SceneViewOptions options;

private:
    void uploadFrame(const Document& doc);
    void drawMapping(const Document& doc);
    void drawReachability(const Document& doc);
    void drawRobot(const Document& doc);

    std::unique_ptr<render::Renderer> renderer_;
    std::unique_ptr<render::GpuPointCloud> cloud_;
    std::uint64_t uploaded_revision_ = ~std::uint64_t{0};
};

}  // namespace grasp::studio
