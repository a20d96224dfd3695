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

namespace grasp::studio {
namespace {
ImTextureID textureId(const render::Texture2D& t) {
    return reinterpret_cast<ImTextureID>(static_cast<intptr_t>(t.id()));
}

// Frame -> metres (`sample` gives the pair of each item) as polylines, broken where frames are
// missing (no hand seen there).
template <class Items, class Sample, class X, class Y>
void drawSeries(ImDrawList* draw, const Items& items, Sample sample, X x_of, Y y_of, ImU32 colour, float thickness) {
    std::vector<ImVec2> run;
    int last = -2;
    auto flush = [&] {
        if (run.size() > 1) draw->AddPolyline(run.data(), static_cast<int>(run.size()), colour, 0, thickness);
        run.clear();
    };
    for (const auto& item : items) {
        const auto [frame, metres] = sample(item);
        if (!std::isfinite(metres)) continue;
        if (frame != last + 1) flush();
        run.emplace_back(x_of(frame), y_of(metres));
        last = frame;
    }
    flush();
}

// The closest hand-object distance per frame, as measured (and, for a synthetic recording, as
// the truth has it), against the threshold that ended the approach: what the operator looks at
// before naming the approach end by hand. A click goes to that frame.
void drawDistancePlot(PlaybackSession& playback, const ObservationSession& observation,
                      const perception::Observation& o) {
    constexpr double kTopM = 0.10;  // higher distances sit on the top edge: only the approach's end matters
    const int count = playback.frameCount();
    if (count < 2 || o.track.empty()) return;
    const ImU32 measured = IM_COL32(90, 170, 255, 255), truth = IM_COL32(170, 170, 170, 255),
                green = IM_COL32(80, 240, 100, 255), orange = IM_COL32(255, 150, 50, 255);
    const double threshold = o.approachThreshold();
    const auto& model = observation.handModel();
    const ImU32 model_colour = IM_COL32(240, 200, 60, 255);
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

    const ImVec2 size(ImGui::GetContentRegionAvail().x, 130.0f);
    const ImVec2 lo = ImGui::GetCursorScreenPos(), hi(lo.x + size.x, lo.y + size.y);
    ImGui::InvisibleButton("##distance_plot", size);
    const bool hovered = ImGui::IsItemHovered();
    auto x_of = [&](double frame) { return lo.x + 4.0f + (size.x - 8.0f) * float(frame / (count - 1)); };
    auto y_of = [&](double m) { return hi.y - 6.0f - (size.y - 10.0f) * float(std::clamp(m, 0.0, kTopM) / kTopM); };
    ImDrawList* draw = ImGui::GetWindowDrawList();
    draw->AddRectFilled(lo, hi, IM_COL32(22, 25, 31, 255));
    for (double m = 0.02; m < kTopM + 1e-9; m += 0.02) {  // a grid line every 2 cm
        draw->AddLine(ImVec2(lo.x, y_of(m)), ImVec2(hi.x, y_of(m)), IM_COL32(48, 53, 63, 255));
        char label[16];
        std::snprintf(label, sizeof label, "%.0f cm", m * 100);
        draw->AddText(ImVec2(lo.x + 4.0f, y_of(m) + 1.0f), IM_COL32(110, 115, 125, 255), label);
    }
    // Frames whose distance is a guess from borrowed depths (the approach does not end on them) are shaded.
    for (const auto& h : o.track)
        if (!o.reliable(h))
            draw->AddRectFilled(ImVec2(x_of(h.frame - 0.5), lo.y), ImVec2(x_of(h.frame + 0.5), hi.y),
                                IM_COL32(60, 45, 45, 255));
    if (o.final_begin >= 0)
        draw->AddRectFilled(ImVec2(x_of(o.final_begin), hi.y - 4), ImVec2(x_of(o.final_end), hi.y), orange);
    draw->AddLine(ImVec2(lo.x, y_of(threshold)), ImVec2(hi.x, y_of(threshold)), green);
    if (model) {
        if (model->taken) {
            const double model_threshold = model->approachThreshold(o.contact_distance_m);
            draw->AddLine(ImVec2(lo.x, y_of(model_threshold)), ImVec2(hi.x, y_of(model_threshold)), model_colour);
        }
        drawSeries(
            draw, model->distances_m, [](const std::pair<int, double>& d) { return d; }, x_of, y_of, model_colour,
            1.5f);
    }
    drawSeries(
        draw, playback.truthDistances(), [](const std::pair<int, double>& d) { return d; }, x_of, y_of, truth, 1.5f);
    drawSeries(
        draw, o.track, [](const perception::HandObservation& h) { return std::pair(h.frame, h.object_distance_m); },
        x_of, y_of, measured, 2.0f);
    if (o.approach_end_frame >= 0)
        draw->AddLine(ImVec2(x_of(o.approach_end_frame), lo.y), ImVec2(x_of(o.approach_end_frame), hi.y), green, 2.0f);
    if (playback.frameIndex() >= 0)
        draw->AddLine(ImVec2(x_of(playback.frameIndex()), lo.y), ImVec2(x_of(playback.frameIndex()), hi.y),
                      IM_COL32(235, 235, 235, 200));

    if (!hovered) return;
    const int frame = std::clamp(
        static_cast<int>(std::lround((ImGui::GetIO().MousePos.x - lo.x - 4.0f) / (size.x - 8.0f) * (count - 1))), 0,
        count - 1);
    if (ImGui::IsItemClicked()) playback.goToFrame(frame);
    std::string tip = "frame " + std::to_string(frame) + ":";
    const auto h = std::find_if(o.track.begin(), o.track.end(), [&](const auto& t) { return t.frame == frame; });
    char text[96];
    if (h == o.track.end() || !std::isfinite(h->object_distance_m)) {
        tip += " no hand";
    } else {
        std::snprintf(text, sizeof text, " measured %.1f cm (%.0f %% of the hand read%s)", h->object_distance_m * 100,
                      h->read_fraction * 100, o.reliable(*h) ? "" : ": a guess");
        tip += text;
    }
    const auto& truth_distances = playback.truthDistances();
    if (const auto t = std::find_if(truth_distances.begin(), truth_distances.end(),
                                    [&](const auto& d) { return d.first == frame; });
        t != truth_distances.end()) {
        std::snprintf(text, sizeof text, ", truth %.1f cm", t->second * 100);
        tip += text;
    }
    if (model) {
        if (const auto m = std::find_if(model->distances_m.begin(), model->distances_m.end(),
                                        [&](const auto& d) { return d.first == frame; });
            m != model->distances_m.end()) {
            std::snprintf(text, sizeof text, ", hand model %.1f cm", m->second * 100);
            tip += text;
        }
    }
    ImGui::SetTooltip("%s", tip.c_str());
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
    drawDistancePlot(playback_, observation_, *o);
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
