#include "panels/viewport_panel.h"

#include <cmath>

#include <imgui.h>

#include "app/document.h"

namespace grasp::studio {

void ViewportPanel::drawGraspLabels() const {
    const auto& g = doc_.grasp.mapping();
    if (!g || !view_.options.show_mapping) return;
    // The labels of the mapped grasp's points, drawn by ImGui at their projections into the image.
    const render::CameraView& view = view_.renderer().view();
    const ImVec2 origin = ImGui::GetItemRectMin(), extent = ImGui::GetItemRectMax();
    ImDrawList* draw = ImGui::GetWindowDrawList();
    draw->PushClipRect(origin, extent, true);
    const std::pair<Eigen::Vector3d, const char*> labels[] = {
        {g->c1_W, "C1"}, {g->c2_W, "C2"}, {g->X_WA.translation(), "A"}, {g->X_WT.translation(), "T"}};
    for (const auto& [p_W, text] : labels) {
        const Eigen::Vector3d p_C = view.X_WC.inverse() * p_W;
        if (p_C.z() <= view.near_m) continue;
        const Eigen::Vector2d uv = view.intrinsics.project(p_C);
        const ImVec2 at(origin.x + float(uv.x()) + 6.0f, origin.y + float(uv.y()) - 16.0f);
        draw->AddText(ImVec2(at.x + 1, at.y + 1), IM_COL32(0, 0, 0, 220), text);
        draw->AddText(at, IM_COL32(255, 240, 120, 255), text);
    }
    draw->PopClipRect();
}

void ViewportPanel::drawContents() {
    const ImVec2 size = ImGui::GetContentRegionAvail();
    const int w = std::max(8, static_cast<int>(size.x)), h = std::max(8, static_cast<int>(size.y));
    view_.render(doc_, w, h);
    const auto texture = reinterpret_cast<ImTextureID>(
        static_cast<intptr_t>(view_.renderer().framebuffer().colorTexture()));
    // GL textures start at the bottom row; flip v so the image is upright.
    ImGui::Image(texture, ImVec2(static_cast<float>(w), static_cast<float>(h)), ImVec2(0, 1), ImVec2(1, 0));
    drawGraspLabels();

    if (!ImGui::IsItemHovered()) return;
    const ImGuiIO& io = ImGui::GetIO();
    if (ImGui::IsMouseDragging(ImGuiMouseButton_Left))
        doc_.camera.rotate(-0.3 * io.MouseDelta.x, 0.3 * io.MouseDelta.y);
    if (ImGui::IsMouseDragging(ImGuiMouseButton_Right) || ImGui::IsMouseDragging(ImGuiMouseButton_Middle))
        doc_.camera.pan(-io.MouseDelta.x / h, io.MouseDelta.y / h);
    if (io.MouseWheel != 0.0f) doc_.camera.zoom(std::pow(0.9, io.MouseWheel));
}

}  // namespace grasp::studio
