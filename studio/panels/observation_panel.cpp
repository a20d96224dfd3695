#include "panels/observation_panel.h"

#include <algorithm>

#include <imgui.h>

#include "app/document.h"

namespace grasp::studio {
namespace {
ImTextureID textureId(const render::Texture2D& t) { return reinterpret_cast<ImTextureID>(static_cast<intptr_t>(t.id())); }
}  // namespace

void ObservationPanel::drawContents(Document& doc) {
    if (!doc.recording()) {
        ImGui::TextDisabled("Open a recording to observe it.");
        return;
    }
    if (doc.observing()) {
        const auto [done, total] = doc.observationProgress();
        ImGui::Text("Observing %s: frame %d of %d", doc.recordingName().c_str(), done, total);
        ImGui::ProgressBar(total ? float(done) / total : 0.0f, ImVec2(-1, 0));
        if (ImGui::Button("Cancel")) doc.cancelObservation();
        return;
    }
    // Frames chosen for one recording mean nothing for the next.
    if (doc.recordingName() != chosen_for_) {
        chosen_for_ = doc.recordingName();
        reference_frame_ = approach_end_ = -1;
    }
    ImGui::SetNextItemWidth(110);
    ImGui::InputInt("reference frame (-1: automatic)", &reference_frame_);
    reference_frame_ = std::clamp(reference_frame_, -1, doc.frameCount() - 1);
    // Where the part of the hand that comes closest is hidden from the camera (a thumb under the
    // hand), the distance rule ends the approach late; the operator, scrubbing the timeline, can
    // tell the frame the hand reaches the object.
    ImGui::SetNextItemWidth(110);
    ImGui::InputInt("approach end (-1: hand-object distance)", &approach_end_);
    approach_end_ = std::clamp(approach_end_, -1, doc.frameCount() - 1);
    ImGui::SameLine();
    if (ImGui::Button("This frame") && doc.frameIndex() >= 0) approach_end_ = doc.frameIndex();
    ImGui::SameLine();
    if (ImGui::Button("Observe")) doc.startObservation(reference_frame_, approach_end_);
    const auto& o = doc.observation();
    if (!o) {
        ImGui::TextDisabled("Not observed yet.");
        return;
    }
    if (o->status != perception::ObservationStatus::Ok) {
        ImGui::TextColored(ImVec4(1, 0.85f, 0.35f, 1), "%s", o->message.c_str());
        return;
    }
    ImGui::Text("reference frame %d, hand in %zu frames, approach group %s", o->reference_frame, o->track.size(),
                o->approach_group.c_str());
    ImGui::Text("approach ends at frame %d (%s); final grasp %d..%d", o->approach_end_frame,
                o->approach_end_by_operator ? "the operator's" : "hand-object distance", o->final_begin, o->final_end);
    ImGui::Text("%d contact candidates in [%.3f %.3f %.3f] .. [%.3f %.3f %.3f] m", o->contact_count, o->contact_min_W.x(),
                o->contact_min_W.y(), o->contact_min_W.z(), o->contact_max_W.x(), o->contact_max_W.y(), o->contact_max_W.z());
    ImGui::Separator();
    const auto& r = doc.recognition();
    if (!r) {
        ImGui::TextDisabled(doc.database() ? "No pre-grasp recognition (too little skin in the ROI)."
                                           : "Open a hand-pose database to recognise the pre-grasp type.");
        return;
    }
    // (Re)make the strip's textures when the recognition changes.
    if (shown_ != &*r || shown_revision_ != doc.databaseRevision()) {
        const rgbd::RgbdFrame frame = doc.recording()->readFrame(r->frame);
        const cv::Rect inside = r->roi & cv::Rect(0, 0, frame.color.cols, frame.color.rows);
        cv::Mat crop(r->roi.size(), CV_8UC3, cv::Scalar(0, 0, 0));
        frame.color(inside).copyTo(crop(inside - r->roi.tl()));
        roi_color_.upload(crop);
        roi_binary_.upload(r->binary);
        neighbours_.clear();
        for (const auto& n : r->neighbours) neighbours_.emplace_back(doc.database()->image(n.id));
        shown_ = &*r;
        shown_revision_ = doc.databaseRevision();
    }
    ImGui::Text("Pre-grasp type %s (robot type %d) from frame %d", r->label.c_str(), r->robot_type, r->frame);
    ImGui::Image(textureId(roi_color_), ImVec2(128, 128));
    ImGui::SameLine();
    ImGui::Image(textureId(roi_binary_), ImVec2(128, 128), ImVec2(0, 0), ImVec2(1, 1), ImVec4(1, 1, 1, 1),
                 ImVec4(0.5f, 0.5f, 0.5f, 1));
    for (size_t i = 0; i < neighbours_.size(); ++i) {
        ImGui::SameLine();
        ImGui::BeginGroup();
        ImGui::Image(textureId(neighbours_[i]), ImVec2(96, 96));
        ImGui::Text("#%lld: %s", static_cast<long long>(r->neighbours[i].id), r->neighbours[i].label.c_str());
        ImGui::Text("d %.2f", r->neighbours[i].distance);
        ImGui::EndGroup();
    }
    ImGui::SetNextItemWidth(90);
    ImGui::InputInt("##label", &add_label_);
    add_label_ = std::clamp(add_label_, 1, 9);
    ImGui::SameLine();
    if (ImGui::Button("Add this ROI to the database with this label")) doc.addRoiToDatabase(std::to_string(add_label_));
}

}  // namespace grasp::studio
