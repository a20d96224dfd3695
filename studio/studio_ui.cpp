#include "studio_ui.h"

#include <imgui.h>

#include "core/errors.h"
#include "panels/database_panel.h"
#include "panels/dispatch_panel.h"
#include "panels/generate_panel.h"
#include "panels/info_panel.h"
#include "panels/log_panel.h"
#include "panels/mapping_panel.h"
#include "panels/observation_panel.h"
#include "panels/record_panel.h"
#include "panels/timeline_panel.h"
#include "panels/viewport_panel.h"

namespace grasp::studio {
namespace {
// The fixed layout (ImGui 1.86 has no docking): the 3D view fills the top left, the recording facts
// sit to its right with the mapping and dispatch as tabs of the same window, the generator below
// them, the timeline and the log run along the bottom.
constexpr float kSideWidth = 330.0f;
constexpr float kTimelineHeight = 118.0f;
constexpr float kLogHeight = 110.0f;
constexpr float kGenerateHeight = 170.0f;
bool isWorkspaceTab(const std::string& id) {
    return id == "3d" || id == "observation" || id == "database" || id == "record";
}
bool isSideTab(const std::string& id) { return id == "info" || id == "mapping" || id == "dispatch"; }
}  // namespace

StudioUi::StudioUi(Document& doc) : doc_(doc), scene_view_(std::make_unique<SceneView>()) {
    // Each panel gets the parts of the document it works on.
    panels_.push_back(std::make_unique<ViewportPanel>(*scene_view_, doc));
    panels_.push_back(std::make_unique<ObservationPanel>(doc.observation, doc.playback, doc.database));
    panels_.push_back(std::make_unique<DatabasePanel>(doc.database));
    panels_.push_back(std::make_unique<InfoPanel>(doc));
    panels_.push_back(std::make_unique<MappingPanel>(doc.grasp, doc.observation));
    panels_.push_back(std::make_unique<DispatchPanel>(doc.grasp, doc.playback, doc.log));
    panels_.push_back(std::make_unique<GeneratePanel>(doc));
    panels_.push_back(std::make_unique<RecordPanel>(doc));
    panels_.push_back(std::make_unique<TimelinePanel>(doc.playback, doc.observation));
    panels_.push_back(std::make_unique<LogPanel>(doc.log));
}

std::vector<std::string> StudioUi::panelIds() const {
    std::vector<std::string> ids;
    for (const auto& p : panels_) ids.push_back(p->id());
    return ids;
}

PanelRect StudioUi::layoutOf(const std::string& id) const {
    const ImVec2 d = ImGui::GetIO().DisplaySize;
    const float top_h = d.y - kTimelineHeight - kLogHeight;
    if (isWorkspaceTab(id)) return {0, 0, d.x - kSideWidth, top_h};  // tabs of one window
    if (isSideTab(id)) return {d.x - kSideWidth, 0, kSideWidth, top_h - kGenerateHeight};
    if (id == "generate") return {d.x - kSideWidth, top_h - kGenerateHeight, kSideWidth, kGenerateHeight};
    if (id == "timeline") return {0, top_h, d.x, kTimelineHeight};
    if (id == "log") return {0, top_h + kTimelineHeight, d.x, kLogHeight};
    return {};
}

// GLFW's key code for F1: the GLFW backend (and the headless one) index io.KeysDown by GLFW codes,
// and ImGui 1.86 names no function keys.
constexpr int kKeyF1 = 290;

void StudioUi::handleShortcuts() {
    const ImGuiIO& io = ImGui::GetIO();
    if (ImGui::IsKeyPressed(kKeyF1, false)) doc_.show_help = !doc_.show_help;
    if (doc_.show_help && ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Escape), false)) doc_.show_help = false;
    if (io.WantTextInput) return;
    if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Space), false))
        doc_.playback.setPlaying(!doc_.playback.playing());
    if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_LeftArrow))) doc_.playback.step(-1);
    if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_RightArrow))) doc_.playback.step(+1);
    if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Home), false)) doc_.playback.goToFrame(0);
    if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_End), false))
        doc_.playback.goToFrame(doc_.playback.frameCount() - 1);
    // [ and ]: the previous and next stage mark (none further that way: the frame stays).
    for (const auto& [key, mark] : {std::pair<int, const char*>{'[', "previous"}, {']', "next"}})
        if (ImGui::IsKeyPressed(key, false))
            if (const auto to = markFrame(doc_.observation.observation(), mark, doc_.playback.frameIndex()))
                doc_.playback.goToFrame(*to);
}

void StudioUi::drawTabs(const std::string& layout_id, const char* window_name, bool (*member)(const std::string&),
                        std::string& active, bool compact) {
    const ImGuiWindowFlags flags = ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                                   ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoTitleBar;
    const PanelRect r = layoutOf(layout_id);
    ImGui::SetNextWindowPos(ImVec2(r.x, r.y));
    ImGui::SetNextWindowSize(ImVec2(r.w, r.h));
    const bool focus = member(doc_.focus_request);
    if (focus) ImGui::SetNextWindowFocus();
    if (compact) ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(2, 2));
    if (ImGui::Begin(window_name, nullptr, flags | (compact ? ImGuiWindowFlags_NoScrollbar : 0))) {
        if (ImGui::BeginTabBar("##tabs")) {
            for (auto& panel : panels_) {
                if (!member(panel->id())) continue;
                const bool select = doc_.focus_request == panel->id();
                if (ImGui::BeginTabItem(panel->title().c_str(), nullptr, select ? ImGuiTabItemFlags_SetSelected : 0)) {
                    active = panel->id();
                    try {
                        panel->drawContents();
                    } catch (const InputError& e) {
                        doc_.playback.setPlaying(false);
                        doc_.log.error(e.what());
                    }
                    ImGui::EndTabItem();
                }
            }
            ImGui::EndTabBar();
        }
    }
    ImGui::End();
    if (compact) ImGui::PopStyleVar();
    if (focus) doc_.focus_request.clear();
}

void StudioUi::drawFrame() {
    try {
        handleShortcuts();
        doc_.playback.advance(ImGui::GetIO().DeltaTime);
        doc_.grasp.advancePlanPlayback(ImGui::GetIO().DeltaTime);
        doc_.stepGeneration();  // one rendered frame per UI frame keeps the window responsive
        doc_.pollTasks();       // an observation or a ros dispatch that finished off the UI thread
    } catch (const InputError& e) {
        doc_.playback.setPlaying(false);
        doc_.log.error(e.what());
    }
    const ImGuiWindowFlags flags = ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                                   ImGuiWindowFlags_NoSavedSettings;
    // The workspace (3D view, observation, database) and the side column (info, mapping, dispatch):
    // each a window of tabs.
    drawTabs("3d", "Workspace###workspace", isWorkspaceTab, active_workspace_tab_, true);
    drawTabs("info", "Side###side", isSideTab, active_side_tab_, false);
    for (auto& panel : panels_) {
        if (isWorkspaceTab(panel->id()) || isSideTab(panel->id())) continue;
        const PanelRect r = layoutOf(panel->id());
        ImGui::SetNextWindowPos(ImVec2(r.x, r.y));
        ImGui::SetNextWindowSize(ImVec2(r.w, r.h));
        if (doc_.focus_request == panel->id()) {
            ImGui::SetNextWindowFocus();
            doc_.focus_request.clear();
        }
        const std::string title = panel->title() + "###" + panel->id();
        if (ImGui::Begin(title.c_str(), nullptr, flags)) {
            try {
                panel->drawContents();
            } catch (const InputError& e) {
                doc_.playback.setPlaying(false);
                doc_.log.error(e.what());
            }
        }
        ImGui::End();
    }
    if (doc_.show_help) drawHelp();
}

void StudioUi::drawHelp() {
    struct Shortcut {
        const char* keys;
        const char* does;
    };
    static const Shortcut kShortcuts[] = {
        {"F1 / Esc", "this help, on and off"},
        {"Space", "play or pause the recording at its frame rate"},
        {"Left / Right", "one frame back or on"},
        {"Home / End", "the first or the last frame"},
        {"[ / ]", "the previous or next stage mark (reference, approach end, final grasp)"},
        {"1 .. 9", "Database tab: relabel the selected sample; Mapping tab: override the type"},
        {"R", "Database tab: reject or restore the selected sample"},
        {"Ctrl+Z / Ctrl+Y", "undo or redo, in the focused Database or Mapping tab"},
        {"Esc", "Dispatch tab: cancel the confirmation"},
        {"3D view: left drag", "orbit"},
        {"3D view: right or middle drag", "pan"},
        {"3D view: wheel", "zoom"},
        {"Distance plot: click", "go to that frame"},
    };
    const ImVec2 display = ImGui::GetIO().DisplaySize;
    const ImVec2 size(620, 390);
    ImGui::SetNextWindowPos(ImVec2((display.x - size.x) / 2, (display.y - size.y) / 2));
    ImGui::SetNextWindowSize(size);
    ImGui::SetNextWindowFocus();
    const ImGuiWindowFlags flags = ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                                   ImGuiWindowFlags_NoSavedSettings;
    if (ImGui::Begin("Shortcuts (F1 or Esc to close)###help", &doc_.show_help, flags)) {
        if (ImGui::BeginTable("shortcuts", 2, ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerV)) {
            ImGui::TableSetupColumn("keys", ImGuiTableColumnFlags_WidthFixed, 210);
            ImGui::TableSetupColumn("does");
            for (const Shortcut& s : kShortcuts) {
                ImGui::TableNextRow();
                ImGui::TableSetColumnIndex(0);
                ImGui::TextUnformatted(s.keys);
                ImGui::TableSetColumnIndex(1);
                ImGui::TextWrapped("%s", s.does);
            }
            ImGui::EndTable();
        }
    }
    ImGui::End();
}

}  // namespace grasp::studio
