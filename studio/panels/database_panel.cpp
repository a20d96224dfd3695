#include "panels/database_panel.h"

#include <algorithm>

#include <imgui.h>

#include "core/errors.h"

namespace grasp::studio {
namespace {

ImTextureID textureId(const render::Texture2D& t) {
    return reinterpret_cast<ImTextureID>(static_cast<intptr_t>(t.id()));
}

bool combo(const char* name, std::string& value, const std::vector<std::string>& options, float width) {
    bool changed = false;
    ImGui::SetNextItemWidth(width);
    if (ImGui::BeginCombo(name, value.empty() ? "any" : value.c_str())) {
        if (ImGui::Selectable("any", value.empty())) value.clear(), changed = true;
        for (const auto& o : options)
            if (ImGui::Selectable(o.c_str(), o == value)) value = o, changed = true;
        ImGui::EndCombo();
    }
    return changed;
}

}  // namespace

void DatabasePanel::reload(db::Database& database) {
    db::SampleFilter filter;
    if (!label_filter_.empty()) filter.label = label_filter_;
    if (!group_filter_.empty()) filter.group = handpose::parseApproachGroup(group_filter_);
    if (!status_filter_.empty()) filter.status = db::parseStatus(status_filter_);
    samples_ = database.samples(filter);
    if (source_filter_[0]) {
        const std::string needle = source_filter_;
        samples_.erase(
            std::remove_if(samples_.begin(), samples_.end(),
                           [&](const db::Sample& s) { return s.source.describe().find(needle) == std::string::npos; }),
            samples_.end());
    }
    examples_ = database.examples(handpose::RecogniserOptions::best().features);
    neighbours_for_ = -1;
}

void DatabasePanel::startEvaluation() {
    db::EvalOptions options;
    options.recogniser = handpose::RecogniserOptions::best();
    database_.startEvaluation(options);
}

void DatabasePanel::findNeighbours() {
    neighbours_.clear();
    neighbours_for_ = selected_;
    auto self = std::find_if(examples_.begin(), examples_.end(), [&](const auto& e) { return e.id == selected_; });
    if (self == examples_.end()) return;
    std::vector<handpose::Example> others;
    for (const auto& e : examples_)
        if (e.id != selected_) others.push_back(e);
    handpose::RecogniserOptions options = handpose::RecogniserOptions::best();
    options.k = 5;
    const handpose::Recogniser recogniser(options, others);
    if (const auto r = recogniser.recognise(self->features, self->group)) neighbours_ = r->neighbours;
}

const render::Texture2D& DatabasePanel::thumbnail(db::Database& database, std::int64_t id) {
    auto it = thumbnails_.find(id);
    if (it != thumbnails_.end()) return it->second;
    static const render::Texture2D empty;
    // Decoding is bounded per frame so a large database scrolls smoothly.
    if (thumbnails_loaded_this_frame_++ > 48) return empty;
    return thumbnails_.emplace(id, render::Texture2D(database.image(id))).first->second;
}

void DatabasePanel::handleKeys() {
    if (!ImGui::IsWindowFocused(ImGuiFocusedFlags_RootAndChildWindows)) return;
    const ImGuiIO& io = ImGui::GetIO();
    if (io.KeyCtrl && ImGui::IsKeyPressed('Z', false)) database_.undo();
    if (io.KeyCtrl && ImGui::IsKeyPressed('Y', false)) database_.redo();
    if (selected_ < 0 || io.KeyCtrl) return;
    for (char c = '1'; c <= '9'; ++c)
        if (ImGui::IsKeyPressed(c, false)) database_.relabel(selected_, std::string(1, c));
    if (ImGui::IsKeyPressed('R', false)) {
        const auto s = database_.database()->sample(selected_);
        if (s)
            database_.setStatus(selected_, s->status == db::SampleStatus::Active ? db::SampleStatus::Rejected
                                                                                 : db::SampleStatus::Active);
    }
}

void DatabasePanel::drawGrid(db::Database& database) {
    const float cell = 76.0f;
    const int columns = std::max(1, static_cast<int>(ImGui::GetContentRegionAvail().x / cell));
    ImGui::BeginChild("##grid", ImVec2(0, 0), false);
    for (size_t i = 0; i < samples_.size(); ++i) {
        const db::Sample& s = samples_[i];
        if (i % columns) ImGui::SameLine();
        ImGui::BeginGroup();
        const render::Texture2D& t = thumbnail(database, s.id);
        const bool is_selected = s.id == selected_;
        const ImVec4 tint = s.status == db::SampleStatus::Rejected ? ImVec4(0.4f, 0.4f, 0.4f, 1) : ImVec4(1, 1, 1, 1);
        const ImVec4 border = is_selected ? ImVec4(1.0f, 0.8f, 0.2f, 1) : ImVec4(0.3f, 0.3f, 0.3f, 1);
        ImGui::Image(textureId(t), ImVec2(64, 64), ImVec2(0, 0), ImVec2(1, 1), tint, border);
        if (ImGui::IsItemClicked()) selected_ = s.id;
        ImGui::Text("%lld: %s", static_cast<long long>(s.id), s.label.c_str());
        ImGui::EndGroup();
    }
    if (samples_.empty()) ImGui::TextDisabled("No sample matches the filters.");
    ImGui::EndChild();
}

void DatabasePanel::drawDetails(db::Database& database) {
    const auto s = selected_ >= 0 ? database.sample(selected_) : std::nullopt;
    if (!s) {
        ImGui::TextDisabled("Click a sample. Keys: 1-9 label, R reject/restore,");
        ImGui::TextDisabled("Ctrl+Z undo, Ctrl+Y redo.");
    } else {
        ImGui::Image(textureId(thumbnail(database, s->id)), ImVec2(128, 128), ImVec2(0, 0), ImVec2(1, 1),
                     ImVec4(1, 1, 1, 1), ImVec4(0.5f, 0.5f, 0.5f, 1));
        ImGui::SameLine();
        ImGui::BeginGroup();
        ImGui::Text("sample %lld", static_cast<long long>(s->id));
        ImGui::Text("label  %s", s->label.c_str());
        ImGui::Text("group  %s", handpose::groupName(s->group).c_str());
        ImGui::Text("status %s", s->status == db::SampleStatus::Active ? "active" : "rejected");
        if (ImGui::Button(s->status == db::SampleStatus::Active ? "Reject (R)" : "Restore (R)"))
            database_.setStatus(s->id, s->status == db::SampleStatus::Active ? db::SampleStatus::Rejected
                                                                             : db::SampleStatus::Active);
        ImGui::EndGroup();
        ImGui::TextWrapped("from %s", s->source.describe().c_str());
        if (neighbours_for_ != selected_) findNeighbours();
        ImGui::Text("Nearest neighbours (best mode):");
        for (const auto& n : neighbours_) {
            ImGui::BeginGroup();
            ImGui::Image(textureId(thumbnail(database, n.id)), ImVec2(40, 40));
            if (ImGui::IsItemClicked()) selected_ = n.id;
            ImGui::Text("%s %.2f", n.label.c_str(), n.distance);
            ImGui::EndGroup();
            ImGui::SameLine();
        }
        ImGui::NewLine();
    }
    ImGui::Separator();
    // The evaluation runs off the UI thread: a progress bar and Cancel while it does.
    if (database_.evaluating()) {
        const auto [done, total] = database_.evaluationProgress();
        ImGui::ProgressBar(total > 0 ? static_cast<float>(done) / total : 0.0f, ImVec2(160, 0),
                           (std::to_string(done) + " / " + std::to_string(total)).c_str());
        ImGui::SameLine();
        if (ImGui::Button("Cancel##evaluation")) database_.cancelEvaluation();
    } else if (ImGui::Button("Evaluate (leave-one-out)")) {
        startEvaluation();
    }
    const auto& report = database_.evaluation();
    if (report && shown_evaluation_ != database_.evaluationRevision()) {
        confusion_.upload(db::drawConfusionMatrix(*report));
        shown_evaluation_ = database_.evaluationRevision();
    }
    if (report) {
        ImGui::SameLine();
        ImGui::Text("accuracy %.3f", report->accuracy());
        const float w = std::min(ImGui::GetContentRegionAvail().x, 260.0f);
        ImGui::Image(textureId(confusion_), ImVec2(w, w * confusion_.height() / std::max(1, confusion_.width())));
        ImGui::Text("Likely mislabelled: %zu", report->suspects.size());
        for (const auto& suspect : report->suspects) {
            const std::string item = "sample " + std::to_string(suspect.id) + ": " + suspect.label +
                                     ", neighbours say " + suspect.suggested;
            if (ImGui::Selectable(item.c_str(), suspect.id == selected_)) selected_ = suspect.id;
        }
    }
}

void DatabasePanel::drawContents() {
    db::Database* database = database_.database();
    if (!database) {
        ImGui::TextDisabled("No hand-pose database open (the project's database file does not exist yet).");
        ImGui::TextDisabled("Create and fill one: grasp-studio db init DB; grasp-studio db seed DB --per-type 20");
        return;
    }
    thumbnails_loaded_this_frame_ = 0;
    bool changed = false;
    changed |= combo("label", label_filter_, {"1", "2", "3", "4", "5", "6", "7", "8", "9"}, 70);
    ImGui::SameLine();
    changed |= combo("group", group_filter_, {"x", "y", "z", "none"}, 70);
    ImGui::SameLine();
    changed |= combo("status", status_filter_, {"active", "rejected"}, 90);
    ImGui::SameLine();
    ImGui::SetNextItemWidth(140);
    changed |= ImGui::InputText("source", source_filter_, sizeof(source_filter_));
    ImGui::SameLine();
    if (ImGui::Button("Undo")) database_.undo();
    ImGui::SameLine();
    if (ImGui::Button("Redo")) database_.redo();
    const std::string filters = label_filter_ + "|" + group_filter_ + "|" + status_filter_ + "|" + source_filter_;
    if (changed || database_.revision() != loaded_revision_ || filters != loaded_filters_) {
        reload(*database);
        loaded_revision_ = database_.revision();
        loaded_filters_ = filters;
    }
    ImGui::SameLine();
    ImGui::Text("%zu samples", samples_.size());
    handleKeys();

    const float details_width = 300.0f;
    ImGui::BeginChild("##samples", ImVec2(ImGui::GetContentRegionAvail().x - details_width, 0), true);
    drawGrid(*database);
    ImGui::EndChild();
    ImGui::SameLine();
    ImGui::BeginChild("##details", ImVec2(0, 0), true);
    drawDetails(*database);
    ImGui::EndChild();
}

}  // namespace grasp::studio
