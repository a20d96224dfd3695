#include "panels/dispatch_panel.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <imgui.h>


namespace grasp::studio {
namespace {

const ImVec4 kGreen(0.35f, 0.9f, 0.45f, 1.0f), kRed(1.0f, 0.35f, 0.3f, 1.0f), kDim(0.6f, 0.6f, 0.6f, 1.0f);

/// The waypoint the plan is at or past at time t.
const robot::Waypoint* waypointAt(const robot::Plan& plan, double t_s) {
    const robot::Waypoint* at = nullptr;
    for (const auto& w : plan.waypoints)
        if (w.time_from_start_s <= t_s + 1e-9) at = &w;
    return at;
}

}  // namespace

void DispatchPanel::drawContents() {
    if (!grasp_.mapping()) {
        ImGui::TextDisabled("Map the observation (Mapping tab), then plan it here.");
        if (!grasp_.dispatchLog().empty()) drawSend();
        return;
    }
    drawPlan();
    if (grasp_.plan()) drawSend();
    drawReach();
}

// Where on the table the grasp can be reproduced: the sweep's button, its progress, and the map as
// a top view (x_W up, y_W to the left, as seen from behind HIRO), one cell per position coloured by
// how many of its turns held, the demonstrated pose crossed.
void DispatchPanel::drawReach() {
    ImGui::Separator();
    if (grasp_.sweeping()) {
        const auto [done, total] = grasp_.sweepProgress();
        ImGui::ProgressBar(total > 0 ? static_cast<float>(done) / total : 0.0f, ImVec2(-80, 0),
                           (std::to_string(done) + " of " + std::to_string(total) + " poses").c_str());
        ImGui::SameLine();
        if (ImGui::Button("Cancel##sweep", ImVec2(-1, 0))) grasp_.cancelSweep();
    } else {
        if (ImGui::Button("Sweep the table")) grasp_.sweepTable();
        if (ImGui::IsItemHovered())
            ImGui::SetTooltip(
                "Where HIRO can reproduce this grasp: the object moved over a 5 cm grid and turned,\n"
                "planned and run in the sim at each pose (grasp-studio reach)");
    }
    const auto& map = grasp_.reachability();
    if (!map) return;
    const pipeline::ReachabilityOptions& o = map->options;
    ImGui::Text("Held at %d of %zu poses%s", map->held(), map->poses.size(), map->complete ? "" : " (stopped)");
    const float cell = 18.0f;
    const ImVec2 origin = ImGui::GetCursorScreenPos();
    ImDrawList* draw = ImGui::GetWindowDrawList();
    auto at = [&](double x, double y) {
        return ImVec2(origin.x + static_cast<float>((o.y_max_m - y) / o.step_m) * cell,
                      origin.y + static_cast<float>((o.x_max_m - x) / o.step_m) * cell);
    };
    for (const pipeline::ReachabilityMap::Cell& cell_at : map->cells()) {
        const ImU32 colour = cell_at.held == cell_at.turns ? IM_COL32(60, 170, 60, 255)
                             : cell_at.held > 0            ? IM_COL32(230, 180, 40, 255)
                                                           : IM_COL32(200, 60, 60, 255);
        const ImVec2 c = at(cell_at.x_m, cell_at.y_m);
        draw->AddRectFilled(ImVec2(c.x + 1, c.y + 1), ImVec2(c.x + cell - 1, c.y + cell - 1), colour);
    }
    const Eigen::Vector3d demo = map->X_WO_demonstrated.translation();
    const ImVec2 d = at(demo.x(), demo.y());
    const ImVec2 m(d.x + cell / 2, d.y + cell / 2);
    draw->AddLine(ImVec2(m.x - 6, m.y), ImVec2(m.x + 6, m.y), IM_COL32(20, 20, 20, 255), 2.0f);
    draw->AddLine(ImVec2(m.x, m.y - 6), ImVec2(m.x, m.y + 6), IM_COL32(20, 20, 20, 255), 2.0f);
    ImGui::Dummy(ImVec2(map->rows * cell, map->columns * cell));
    ImGui::TextColored(kDim, "x %.2f-%.2f m up, y %.2f-%.2f m to the left; + demonstrated", o.x_min_m, o.x_max_m,
                       o.y_min_m, o.y_max_m);
    for (const auto& [outcome, count] : map->outcomes()) ImGui::TextColored(kDim, "%4d  %s", count, outcome.c_str());
}

void DispatchPanel::drawPlan() {
    ImGui::RadioButton("auto", &arm_, 0);
    ImGui::SameLine();
    ImGui::RadioButton("left", &arm_, 1);
    ImGui::SameLine();
    ImGui::RadioButton("right", &arm_, 2);
    ImGui::SameLine();
    if (ImGui::Button("Plan", ImVec2(-1, 0)))
        grasp_.planMapped(arm_ == 0   ? robot::ArmChoice::Auto
                          : arm_ == 1 ? robot::ArmChoice::Left
                                      : robot::ArmChoice::Right);

    const auto& plan = grasp_.plan();
    if (!plan) {
        if (grasp_.planReason().empty()) {
            ImGui::TextDisabled("Not planned yet.");
        } else {
            ImGui::PushStyleColor(ImGuiCol_Text, kRed);
            ImGui::TextWrapped("No plan: %s", grasp_.planReason().c_str());
            ImGui::PopStyleColor();
        }
        for (const auto& a : grasp_.planAttempts())
            ImGui::TextWrapped("%s: %s", robot::armName(a.arm).c_str(), a.reached ? "reaches" : a.reason.c_str());
        return;
    }
    ImGui::Text("%s arm, %zu waypoints, %.2f s, closing to %.1f mm", robot::armName(plan->arm).c_str(),
                plan->waypoints.size(), plan->duration_s(), 1000.0 * plan->close_width_m);
    if (plan->safe()) ImGui::TextColored(kGreen, "SAFE: every check passes");
    else {
        ImGui::PushStyleColor(ImGuiCol_Text, kRed);
        ImGui::TextWrapped("REFUSED: %s", plan->refusal().c_str());
        ImGui::PopStyleColor();
    }
    // The checks: name, then the figure against its limit.
    if (ImGui::BeginTable("##checks", 2, ImGuiTableFlags_RowBg | ImGuiTableFlags_SizingStretchProp)) {
        for (const auto& c : plan->checks) {
            ImGui::TableNextRow();
            ImGui::TableNextColumn();
            ImGui::TextColored(c.ok ? kGreen : kRed, "%s %s", c.ok ? "ok " : "BAD", c.name.c_str());
            if (!c.detail.empty() && ImGui::IsItemHovered()) ImGui::SetTooltip("%s", c.detail.c_str());
            ImGui::TableNextColumn();
            ImGui::TextColored(c.ok ? kGreen : kRed, "%.3g", c.value);
            ImGui::SameLine(0, 4);
            ImGui::TextColored(kDim, "(%.3g) %s", c.limit, c.unit.c_str());
        }
        ImGui::EndTable();
    }
    for (const auto& note : plan->notes) {
        ImGui::PushStyleColor(ImGuiCol_Text, kDim);
        ImGui::TextWrapped("%s", note.c_str());
        ImGui::PopStyleColor();
    }
    for (const auto& a : plan->attempts)
        if (!a.reached) ImGui::TextColored(kDim, "%s arm: %s", robot::armName(a.arm).c_str(), a.reason.c_str());

    // HIRO's playback along the plan.
    ImGui::Separator();
    if (ImGui::Button(grasp_.planPlaying() ? "Pause##plan" : "Play##plan", ImVec2(48, 0)))
        grasp_.setPlanPlaying(!grasp_.planPlaying());
    ImGui::SameLine();
    float t = static_cast<float>(grasp_.planTime());
    ImGui::SetNextItemWidth(-90);
    if (ImGui::SliderFloat("##plan_time", &t, 0.0f, static_cast<float>(plan->duration_s()), "%.2f s")) {
        grasp_.setPlanPlaying(false);
        grasp_.setPlanTime(t);
    }
    ImGui::SameLine();
    const robot::Waypoint* w = waypointAt(*plan, grasp_.planTime());
    ImGui::TextUnformatted(w ? w->name.c_str() : "");
}

void DispatchPanel::drawSend() {
    if (folder_for_ != playback_.recordingName() || folder_[0] == '\0') {
        const std::string dir = grasp_.defaultDispatchDir().string();
        std::snprintf(folder_.data(), folder_.size(), "%s", dir.c_str());
        folder_for_ = playback_.recordingName();
    }
    ImGui::Separator();
    if (grasp_.dispatching()) {
        // The buttons come back when ROS answers, or its timeouts say why not.
        const char* master = std::getenv("ROS_MASTER_URI");
        ImGui::Text("Sending to ros (%s)...", master ? master : "no ROS_MASTER_URI");
    } else if (grasp_.plan()) {
        if (ImGui::Button("Sim")) grasp_.dispatchPlan("sim");  // harmless: no confirmation
        ImGui::SameLine();
        if (ImGui::Button("File")) pending_target_ = std::string("file:") + folder_.data();
        ImGui::SameLine();
        if (ImGui::Button("ROS")) pending_target_ = "ros";
        ImGui::SameLine();
        ImGui::SetNextItemWidth(-1);
        ImGui::InputText("##folder", folder_.data(), folder_.size());
        if (!pending_target_.empty() && !ImGui::IsPopupOpen("Confirm dispatch")) ImGui::OpenPopup("Confirm dispatch");
    }
    const ImVec2 centre(ImGui::GetIO().DisplaySize.x * 0.5f, ImGui::GetIO().DisplaySize.y * 0.5f);
    ImGui::SetNextWindowPos(centre, ImGuiCond_Appearing, ImVec2(0.5f, 0.5f));
    if (ImGui::BeginPopupModal("Confirm dispatch", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
        const auto& plan = grasp_.plan();
        if (pending_target_ == "ros") {
            const char* master = std::getenv("ROS_MASTER_URI");
            ImGui::Text("Publish the plan to HIRO's arm controller on the ROS master");
            ImGui::Text("%s?", master ? master : "(ROS_MASTER_URI is not set)");
        } else {
            ImGui::Text("Write the trajectory and the hironx script to");
            ImGui::Text("%s?", pending_target_.substr(5).c_str());
        }
        if (plan)
            ImGui::Text("%s arm, %.2f s, closing to %.1f mm.", robot::armName(plan->arm).c_str(), plan->duration_s(),
                        1000.0 * plan->close_width_m);
        if (plan && !plan->safe()) ImGui::TextColored(kRed, "The plan is unsafe: it will be refused.");
        if (ImGui::Button("Send", ImVec2(100, 0))) {
            grasp_.dispatchPlan(pending_target_);
            pending_target_.clear();
            ImGui::CloseCurrentPopup();
        }
        ImGui::SameLine();
        if (ImGui::Button("Cancel", ImVec2(100, 0)) || ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Escape))) {
            log_.info("dispatch to " + pending_target_ + " cancelled");
            pending_target_.clear();
            ImGui::CloseCurrentPopup();
        }
        ImGui::EndPopup();
    }
    // What was sent, newest first.
    const auto& sent = grasp_.dispatchLog();
    if (sent.empty()) {
        ImGui::TextDisabled("Nothing sent yet.");
        return;
    }
    ImGui::Text("Sent:");
    for (auto it = sent.rbegin(); it != sent.rend(); ++it) {
        ImGui::PushStyleColor(ImGuiCol_Text, it->sent ? kGreen : kRed);
        ImGui::TextWrapped("%s %s: %s", it->sent ? "sent" : "not sent", it->target.c_str(), it->message.c_str());
        ImGui::PopStyleColor();
    }
}

}  // namespace grasp::studio
