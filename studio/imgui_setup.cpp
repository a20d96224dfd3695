#include "imgui_setup.h"

#include <imgui.h>

namespace grasp::studio {

void createImGuiContext() {
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr;
    io.LogFilename = nullptr;
    // ImGui's built-in font (ProggyClean) ships inside libimgui itself: a fixed font that cannot
    // drift with the system's font packages, which keeps golden screenshots stable.
    io.Fonts->AddFontDefault();
    ImGui::StyleColorsDark();
    ImGuiStyle& style = ImGui::GetStyle();
    style.WindowRounding = 0.0f;
    style.FrameRounding = 2.0f;
}

void destroyImGuiContext() { ImGui::DestroyContext(); }

}  // namespace grasp::studio
