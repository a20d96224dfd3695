#include "panels/timeline_panel.h"

#include <imgui.h>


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
    ImGui::SetNextItemWidth(-1);
    int frame = playback_.frameIndex();
    if (ImGui::SliderInt("##frame", &frame, 0, count - 1, "%d")) playback_.goToFrame(frame);
    // The observation's stages as marks on the slider: the approach end in green, the final grasp
    // stage as an orange bar.
    if (const auto& o = observation_.observation(); o && o->status == perception::ObservationStatus::Ok && count > 1) {
        const ImVec2 lo = ImGui::GetItemRectMin(), hi = ImGui::GetItemRectMax();
        auto x_of = [&](int f) { return lo.x + 6.0f + (hi.x - lo.x - 12.0f) * float(f) / float(count - 1); };
        ImDrawList* draw = ImGui::GetWindowDrawList();
        if (o->final_begin >= 0)
            draw->AddRectFilled(ImVec2(x_of(o->final_begin), hi.y - 4), ImVec2(x_of(o->final_end), hi.y),
                                IM_COL32(255, 150, 50, 255));
        if (o->approach_end_frame >= 0)
            draw->AddLine(ImVec2(x_of(o->approach_end_frame), lo.y), ImVec2(x_of(o->approach_end_frame), hi.y),
                          IM_COL32(80, 240, 100, 255), 2.0f);
    }
}

}  // namespace grasp::studio
