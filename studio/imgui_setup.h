// One ImGui configuration for the window and for headless runs, so both look the same.
#pragma once

namespace grasp::studio {

/// Creates the ImGui context with the studio's style and font. No ini file: the layout is fixed,
/// and a stray imgui.ini must never change what a screenshot shows.
void createImGuiContext();
void destroyImGuiContext();

}  // namespace grasp::studio
