#include "panels/generate_panel.h"

#include <imgui.h>

#include "app/document.h"
#include "synth/objects.h"

namespace grasp::studio {

void GeneratePanel::drawContents() {
    if (doc_.generating()) {
        const auto [done, total] = doc_.generationProgress();
        ImGui::Text("Rendering %s", doc_.generationName().c_str());
        ImGui::ProgressBar(total ? float(done) / total : 0.0f, ImVec2(-1, 0));
        if (ImGui::Button("Cancel")) doc_.cancelGeneration();
        return;
    }
    const auto& names = synth::objectNames();
    ImGui::SetNextItemWidth(120);
    if (ImGui::BeginCombo("object", names[object_].c_str())) {
        for (int i = 0; i < static_cast<int>(names.size()); ++i)
            if (ImGui::Selectable(names[i].c_str(), i == object_)) {
                object_ = i;
                type_index_ = 0;
            }
        ImGui::EndCombo();
    }
    const synth::ObjectModel object = synth::makeObject(names[object_]);
    const int type = object.regions[std::min<size_t>(type_index_, object.regions.size() - 1)].human_type;
    ImGui::SameLine();
    ImGui::SetNextItemWidth(60);
    if (ImGui::BeginCombo("type", std::to_string(type).c_str())) {
        for (int i = 0; i < static_cast<int>(object.regions.size()); ++i)
            if (ImGui::Selectable(std::to_string(object.regions[i].human_type).c_str(), i == type_index_))
                type_index_ = i;
        ImGui::EndCombo();
    }
    ImGui::SetNextItemWidth(200);
    ImGui::InputFloat3("x, y, yaw", pose_, "%.2f");
    ImGui::SetNextItemWidth(90);
    ImGui::InputInt("seed", &seed_);
    ImGui::SameLine();
    ImGui::SetNextItemWidth(80);
    ImGui::InputInt("frames", &frames_, 10);
    ImGui::SetNextItemWidth(120);
    ImGui::SliderFloat("variation", &variation_, 0.0f, 1.0f, "%.2f");
    ImGui::SameLine();
    ImGui::Checkbox("noise", &noise_);
    const bool can = doc_.project().has_value();
    if (!can) ImGui::BeginDisabled();
    if (ImGui::Button("Generate into project")) {
        nlohmann::json generator = {{"kind", "virtual-kinect"},
                                    {"object", names[object_]},
                                    {"grasp", type},
                                    {"seed", seed_},
                                    {"object_pose", {pose_[0], pose_[1], pose_[2]}},
                                    {"frames", frames_},
                                    {"variation", variation_},
                                    {"noise", noise_}};
        doc_.startGeneration(names[object_] + "_" + std::to_string(type) + "_seed" + std::to_string(seed_), generator);
    }
    if (!can) {
        ImGui::EndDisabled();
        ImGui::TextDisabled("Open a project to generate into it.");
    }
}

}  // namespace grasp::studio
