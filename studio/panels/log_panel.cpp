#include "panels/log_panel.h"

#include <imgui.h>


namespace grasp::studio {

void LogPanel::drawContents() {
    ImGui::BeginChild("##log_lines");
    for (const auto& line : log_.lines()) {
        const ImVec4 color = line.level == LogLevel::Error     ? ImVec4(1.0f, 0.45f, 0.4f, 1.0f)
                             : line.level == LogLevel::Warning ? ImVec4(1.0f, 0.85f, 0.35f, 1.0f)
                                                               : ImVec4(0.85f, 0.85f, 0.85f, 1.0f);
        ImGui::TextColored(color, "%s", line.text.c_str());
    }
    // Follow new lines, as a terminal does.
    if (log_.lines().size() != seen_lines_) {
        ImGui::SetScrollHereY(1.0f);
        seen_lines_ = log_.lines().size();
    }
    ImGui::EndChild();
}

}  // namespace grasp::studio
