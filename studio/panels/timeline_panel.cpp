#include "panels/timeline_panel.h"

#include <imgui.h>

#include "panels/distance_plot.h"


namespace grasp::studio {

void TimelinePanel::drawContents() {
    const int count = playback_.frameCount();
    if (count == 0) {
        ImGui::TextDisabled("No recording open.");
        return;
    }
    if (ImGui::Button("|<")) playback_.goToFrame(0);
    ImGui::SameLine();
    if (ImGui::Button("<")) playback_.step(-1);
    ImGui::SameLine();
    if (ImGui::Button(playback_.playing() ? "Pause" : "Play ", ImVec2(56, 0)))
        playback_.setPlaying(!playback_.playing());
    ImGui::SameLine();
    if (ImGui::Button(">")) playback_.step(+1);
    ImGui::SameLine();
    if (ImGui::Button(">|")) playback_.goToFrame(count - 1);
    ImGui::SameLine();
    const double fps = playback_.recording()->info().fps;
    ImGui::Text("frame %3d / %d   t = %6.3f s", playback_.frameIndex(), count - 1, playback_.frameIndex() / fps);
    const perception::Observation* observed = observation_.observation();
    if (!stageMarks(observed).empty()) {
        // The stage marks: the previous and next ([ and ]) and the two the operator checks most.
        const auto jump = [&](const char* label, const char* mark, const char* tip) {
            ImGui::SameLine();
            const std::optional<int> to = markFrame(observed, mark, playback_.frameIndex());
            ImGui::BeginDisabled(!to);  // none that way: greyed
            if (ImGui::Button(label) && to) playback_.goToFrame(*to);
            ImGui::EndDisabled();
            if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled)) ImGui::SetTooltip("%s", tip);
        };
        jump("<< mark", "previous", "the previous stage mark ([)");
        jump("mark >>", "next", "the next stage mark (])");
        jump("approach end", "approach_end", "the frame where the approach ends (green)");
        jump("final grasp", "final_grasp", "the first frame of the final grasp stage (orange)");
    }
    ImGui::SetNextItemWidth(-1);
    int frame = playback_.frameIndex();
    if (ImGui::SliderInt("##frame", &frame, 0, count - 1, "%d")) playback_.goToFrame(frame);
    // The observation's stages as marks on the slider: the approach end in green, the final grasp
    // stage as an orange bar.
    if (const auto* o = observed; o && o->status == perception::ObservationStatus::Ok && count > 1) {
        const ImVec2 lo = ImGui::GetItemRectMin(), hi = ImGui::GetItemRectMax();
        auto x_of = [&](int f) { return lo.x + 6.0f + (hi.x - lo.x - 12.0f) * float(f) / float(count - 1); };
        ImDrawList* draw = ImGui::GetWindowDrawList();
        if (o->final_begin >= 0)
            draw->AddRectFilled(ImVec2(x_of(o->final_begin), hi.y - 4), ImVec2(x_of(o->final_end), hi.y),
                                IM_COL32(255, 150, 50, 255));
        if (o->approach_end_frame >= 0)
            draw->AddLine(ImVec2(x_of(o->approach_end_frame), lo.y), ImVec2(x_of(o->approach_end_frame), hi.y),
                          IM_COL32(80, 240, 100, 255), 2.0f);
        // Under the slider, the hand-object distance, frame for frame with it.
        drawDistancePlot(playback_, observation_, *o, 34.0f, false);
    }
}

}  // namespace grasp::studio
