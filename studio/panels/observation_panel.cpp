#include "panels/observation_panel.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <imgui.h>

#include "app/database_session.h"
#include "app/observation_session.h"
#include "app/playback_session.h"
#include "panels/distance_plot.h"

namespace grasp::studio {
namespace {
ImTextureID textureId(const render::Texture2D& t) {
    return reinterpret_cast<ImTextureID>(static_cast<intptr_t>(t.id()));
}

// What the distance plot's colours and thresholds are.
void drawDistanceLegend(PlaybackSession& playback, const ObservationSession& observation,
                        const perception::Observation& o) {
    constexpr double kTopM = 0.10;  // higher distances sit on the top edge: only the approach's end matters
    if (playback.frameCount() < 2 || o.track.empty()) return;
    const ImU32 measured = kMeasuredColour, truth = kTruthColour, green = kThresholdColour;
    const double threshold = o.approachThreshold();
    const auto& model = observation.handModel();
    const ImU32 model_colour = kModelColour;
    ImGui::Text("closest hand-object distance, 0..%.0f cm:", kTopM * 100);
    ImGui::SameLine();
    ImGui::TextColored(ImColor(measured), "measured");
    if (!playback.truthDistances().empty()) {
        ImGui::SameLine();
        ImGui::TextColored(ImColor(truth), "truth");
    }
    ImGui::SameLine();
    ImGui::TextColored(ImColor(green), "threshold %.1f cm (%.1f + hidden %.1f)", threshold * 100,
                       o.contact_distance_m * 100, o.hidden_offset_m * 100);
    ImGui::SameLine();
    ImGui::TextColored(ImColor(IM_COL32(150, 110, 110, 255)), "shaded: too few readings");
    if (model) {
        // The model's distance, with its threshold where its end was taken.
        ImGui::TextColored(ImColor(model_colour), "type %d hand model (fit %.1f mm RMS): %s", model->human_type,
                           model->fit_rms_m * 1000,
                           model->taken
                               ? "its nearest part hidden, its end taken"
                               : (model->approach_end_frame < 0 ? "no end" : "its nearest part in sight, not taken"));
        if (model->taken) {
            ImGui::SameLine();
            ImGui::TextColored(ImColor(model_colour), "threshold %.1f cm (%.1f + model at rest %.1f)",
                               model->approachThreshold(o.contact_distance_m) * 100, o.contact_distance_m * 100,
                               model->resting_distance_m * 100);
        }
    }
}

}  // namespace

void ObservationPanel::drawContents() {
    if (!playback_.recording()) {
        ImGui::TextDisabled("Open a recording to observe it.");
        return;
    }
    if (observation_.running()) {
        const auto [done, total] = observation_.progress();
        ImGui::Text("Observing %s: frame %d of %d", playback_.recordingName().c_str(), done, total);
        ImGui::ProgressBar(total ? float(done) / total : 0.0f, ImVec2(-1, 0));
        if (ImGui::Button("Cancel")) observation_.cancel();
        return;
    }
    // Frames chosen for one recording mean nothing for the next.
    if (playback_.recordingName() != chosen_for_) {
        chosen_for_ = playback_.recordingName();
        reference_frame_ = approach_end_ = -1;
    }
    ImGui::SetNextItemWidth(110);
    ImGui::InputInt("reference frame (-1: automatic)", &reference_frame_);
    reference_frame_ = std::clamp(reference_frame_, -1, playback_.frameCount() - 1);
    // Where the part of the hand that comes closest is hidden from the camera (a thumb under the
    // hand), the distance rule ends the approach late; the operator, scrubbing the timeline, can
    // tell the frame the hand reaches the object.
    ImGui::SetNextItemWidth(110);
    ImGui::InputInt("approach end (-1: hand-object distance)", &approach_end_);
    approach_end_ = std::clamp(approach_end_, -1, playback_.frameCount() - 1);
    ImGui::SameLine();
    if (ImGui::Button("This frame") && playback_.frameIndex() >= 0) approach_end_ = playback_.frameIndex();
    ImGui::SameLine();
    if (ImGui::Button("Observe")) observation_.start(playback_, database_, reference_frame_, approach_end_);
    const auto& o = observation_.observation();
    if (!o) {
        ImGui::TextDisabled("Not observed yet.");
        return;
    }
    if (o->status != perception::ObservationStatus::Ok) {
        ImGui::TextColored(ImVec4(1, 0.85f, 0.35f, 1), "%s", o->message.c_str());
        return;
    }
    ImGui::Text("reference frame %d, hand in %zu frames, approach group %s", o->reference_frame, o->track.size(),
                o->approach_group.empty() ? "unknown (too little reliable travel)" : o->approach_group.c_str());
    ImGui::Text("approach ends at frame %d (%s); final grasp %d..%d", o->approach_end_frame,
                o->approach_end_by_operator
                    ? "the operator's"
                    : (o->approach_end_by_hand_model ? "the hand model's" : "hand-object distance"),
                o->final_begin, o->final_end);
    ImGui::Text("%d contact candidates (%s) in [%.3f %.3f %.3f] .. [%.3f %.3f %.3f] m", o->contact_count,
                o->contacts_nearest_hand ? "nearest the hand: it hides none" : "hidden by the hand",
                o->contact_min_W.x(), o->contact_min_W.y(), o->contact_min_W.z(), o->contact_max_W.x(),
                o->contact_max_W.y(), o->contact_max_W.z());
    if (!o->near_range_warning.empty()) {
        ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1, 0.85f, 0.35f, 1));
        ImGui::TextWrapped("%s", o->near_range_warning.c_str());
        ImGui::PopStyleColor();
        if (observation_.handModel() && !observation_.handModel()->depth_frames.empty())
            ImGui::TextWrapped("%s.", perception::nearRangeDepthNote(*observation_.handModel()).c_str());
    }
    drawDistanceLegend(playback_, observation_, *o);
    drawDistancePlot(playback_, observation_, *o, 130.0f, true);
    ImGui::Separator();
    const auto& r = observation_.recognition();
    if (!r) {
        if (database_.database())
            ImGui::TextDisabled("No pre-grasp recognition: %s.", observation_.result()->recognition.reason().c_str());
        else ImGui::TextDisabled("Open a hand-pose database to recognise the pre-grasp type.");
        return;
    }
    // (Re)make the strip's textures when the recognition changes.
    // By what the strip shows, not by address: a new recognition (another recording observed) can
    // take the old one's place in memory, and the strip then kept the first recording's images.
    std::string key = playback_.recordingName() + "|" + std::to_string(r->frame) + "|" + std::to_string(r->roi.x) +
                      "," + std::to_string(r->roi.y) + "," + std::to_string(r->roi.width) + "," +
                      std::to_string(r->roi.height) + "|" + std::to_string(database_.revision());
    for (const auto& n : r->neighbours) key += "|" + std::to_string(n.id);
    if (key != shown_key_) {
        const rgbd::RgbdFrame frame = playback_.recording()->readFrame(r->frame);
        const cv::Rect inside = r->roi & cv::Rect(0, 0, frame.color.cols, frame.color.rows);
        cv::Mat crop(r->roi.size(), CV_8UC3, cv::Scalar(0, 0, 0));
        frame.color(inside).copyTo(crop(inside - r->roi.tl()));
        roi_color_.upload(crop);
        roi_binary_.upload(r->binary);
        neighbours_.clear();
        for (const auto& n : r->neighbours) neighbours_.emplace_back(database_.database()->image(n.id));
        shown_key_ = key;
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
    if (ImGui::Button("Add this ROI to the database with this label"))
        observation_.addRoiTo(database_, std::to_string(add_label_));
}

}  // namespace grasp::studio
