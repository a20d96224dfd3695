#include "panels/viewport_panel.h"

#include <cmath>

#include <imgui.h>

#include "app/document.h"

namespace grasp::studio {

void ViewportPanel::drawContents(Document& doc) {
    const ImVec2 size = ImGui::GetContentRegionAvail();
    const int w = std::max(8, static_cast<int>(size.x)), h = std::max(8, static_cast<int>(size.y));
    view_.render(doc, w, h);
    const auto texture = reinterpret_cast<ImTextureID>(static_cast<intptr_t>(view_.renderer().framebuffer().colorTexture()));
    // GL textures start at the bottom row; flip v so the image is upright.
    ImGui::Image(texture, ImVec2(static_cast<float>(w), static_cast<float>(h)), ImVec2(0, 1), ImVec2(1, 0));

    if (!ImGui::IsItemHovered()) return;
    const ImGuiIO& io = ImGui::GetIO();
    if (ImGui::IsMouseDragging(ImGuiMouseButton_Left)) doc.camera.rotate(-0.3 * io.MouseDelta.x, 0.3 * io.MouseDelta.y);
    if (ImGui::IsMouseDragging(ImGuiMouseButton_Right) || ImGui::IsMouseDragging(ImGuiMouseButton_Middle))
        doc.camera.pan(-io.MouseDelta.x / h, io.MouseDelta.y / h);
    if (io.MouseWheel != 0.0f) doc.camera.zoom(std::pow(0.9, io.MouseWheel));
}

}  // namespace grasp::studio
