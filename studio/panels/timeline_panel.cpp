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
}

}  // namespace grasp::studio
