#include "panels/mapping_panel.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <imgui.h>

#include "grasp/grasp_types.h"

namespace grasp::studio {
namespace {

void vectorRow(const char* label, const Eigen::Vector3d& v, const char* unit, double scale = 1.0) {
    ImGui::Text("%-10s %7.3f %7.3f %7.3f %s", label, scale * v.x(), scale * v.y(), scale * v.z(), unit);
}

}  // namespace

void MappingPanel::drawContents() {
    const ImGuiIO& io = ImGui::GetIO();
    const bool focused = ImGui::IsWindowFocused(ImGuiFocusedFlags_RootAndChildWindows) && !io.WantTextInput;
    if (focused && io.KeyCtrl && ImGui::IsKeyPressed('Z', false)) grasp_.undoMapping();
    if (focused && io.KeyCtrl && ImGui::IsKeyPressed('Y', false)) grasp_.redoMapping();
    if (focused && !io.KeyCtrl)
        for (int t = 1; t <= 9; ++t)
            if (ImGui::IsKeyPressed('0' + t, false)) grasp_.setHumanTypeOverride(t);

    if (!observation_.observation()) {
        ImGui::TextDisabled("Observe the recording (Observation tab), then map it.");
        return;
    }
    if (ImGui::Button("Map")) grasp_.mapObservation();
    ImGui::SameLine();
    int mode = grasp_.mappingSettings().mode == grasping::MappingMode::Paper ? 0 : 1;
    if (ImGui::RadioButton("paper", &mode, 0)) grasp_.setMappingMode(grasping::MappingMode::Paper);
    ImGui::SameLine();
    if (ImGui::RadioButton("oriented", &mode, 1)) grasp_.setMappingMode(grasping::MappingMode::Oriented);

    // The type: recognised or overridden, and the override buttons.
    const MappingSettings& s = grasp_.mappingSettings();
    const int human = grasp_.mappingHumanType();
    if (human > 0)
        ImGui::Text("human type %d (%s) -> robot type %d", human, s.human_type_override ? "override" : "recognised",
                    grasping::robotType(human));
    else ImGui::TextColored(ImVec4(1, 0.85f, 0.35f, 1), "no pre-grasp type: pick one");
    for (int t = 1; t <= 9; ++t) {
        if (t > 1) ImGui::SameLine(0, 3);
        const bool on = s.human_type_override == t;
        if (on) ImGui::PushStyleColor(ImGuiCol_Button, ImGui::GetStyleColorVec4(ImGuiCol_ButtonActive));
        if (ImGui::Button(std::to_string(t).c_str(), ImVec2(22, 0))) grasp_.setHumanTypeOverride(t);
        if (on) ImGui::PopStyleColor();
    }
    ImGui::SameLine(0, 3);
    if (ImGui::Button("recog.")) grasp_.setHumanTypeOverride(0);

    const auto& g = grasp_.mapping();
    if (!g) {
        ImGui::Separator();
        if (grasp_.mappingReason().empty()) ImGui::TextDisabled("Not mapped yet.");
        else ImGui::TextWrapped("No mapping: %s", grasp_.mappingReason().c_str());
    } else {
        ImGui::Separator();
        ImGui::Text("width      %.1f mm (%s mode)", 1000.0 * g->width_m, grasping::modeName(g->mode).c_str());
        vectorRow("approach A", g->X_WA.translation(), "m");
        vectorRow("  x_A", g->X_WA.linear().col(0), "");
        vectorRow("  y_A", g->X_WA.linear().col(1), "");
        vectorRow("target T", g->X_WT.translation(), "m");
        vectorRow("C1", g->c1_W, "m");
        vectorRow("C2", g->c2_W, "m");
        ImGui::Text("line fit  %d of %d points, rms %.1f mm", g->line.inliers, g->track_points, 1000.0 * g->line.rms_m);
        ImGui::Text("          %.0f mm long, %.1f deg off axis", 1000.0 * g->line.extent_m, g->line_axis_deviation_deg);
    }

    // Nudging the target along its own axes.
    ImGui::Separator();
    ImGui::Text("nudge T");
    ImGui::SameLine();
    ImGui::SetNextItemWidth(70);
    ImGui::InputInt("mm##step", &step_mm_);
    step_mm_ = std::clamp(step_mm_, 1, 50);
    for (int axis = 0; axis < 3; ++axis) {
        if (axis) ImGui::SameLine(0, 10);
        ImGui::PushID(axis);
        ImGui::Text("%c", "xyz"[axis]);
        ImGui::SameLine(0, 3);
        if (ImGui::Button("-", ImVec2(22, 0))) grasp_.nudgeTarget(axis, -step_mm_);
        ImGui::SameLine(0, 2);
        if (ImGui::Button("+", ImVec2(22, 0))) grasp_.nudgeTarget(axis, +step_mm_);
        ImGui::PopID();
    }
    ImGui::Text("offset    %+.0f %+.0f %+.0f mm along T", s.target_nudge_mm.x(), s.target_nudge_mm.y(),
                s.target_nudge_mm.z());
    if (!grasp_.canUndoMapping()) ImGui::BeginDisabled();
    if (ImGui::Button("Undo")) grasp_.undoMapping();
    if (!grasp_.canUndoMapping()) ImGui::EndDisabled();
    ImGui::SameLine();
    if (!grasp_.canRedoMapping()) ImGui::BeginDisabled();
    if (ImGui::Button("Redo")) grasp_.redoMapping();
    if (!grasp_.canRedoMapping()) ImGui::EndDisabled();
    ImGui::SameLine();
    ImGui::TextDisabled("Ctrl+Z, Ctrl+Y");
}

}  // namespace grasp::studio
