#include "panels/timeline_panel.h"

#include <imgui.h>

#include "app/document.h"

namespace grasp::studio {

void TimelinePanel::drawContents(Document& doc) {
    const int count = doc.frameCount();
    if (count == 0) {
        ImGui::TextDisabled("No recording open.");
        return;
    }
    if (ImGui::Button("|<")) doc.goToFrame(0);
    ImGui::SameLine();
    if (ImGui::Button("<")) doc.step(-1);
    ImGui::SameLine();
    if (ImGui::Button(doc.playing() ? "Pause" : "Play ", ImVec2(56, 0))) doc.setPlaying(!doc.playing());
    ImGui::SameLine();
    if (ImGui::Button(">")) doc.step(+1);
    ImGui::SameLine();
    if (ImGui::Button(">|")) doc.goToFrame(count - 1);
    ImGui::SameLine();
    const double fps = doc.recording()->info().fps;
    ImGui::Text("frame %3d / %d   t = %6.3f s", doc.frameIndex(), count - 1, doc.frameIndex() / fps);
    ImGui::SetNextItemWidth(-1);
    int frame = doc.frameIndex();
    if (ImGui::SliderInt("##frame", &frame, 0, count - 1, "%d")) doc.goToFrame(frame);
    // The observation's stages as marks on the slider: the approach end in green, the final grasp
    // stage as an orange bar.
    if (const auto& o = doc.observation(); o && o->status == perception::ObservationStatus::Ok && count > 1) {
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
