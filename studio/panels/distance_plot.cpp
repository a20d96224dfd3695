#include "panels/distance_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace grasp::studio {
namespace {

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

}  // namespace

void drawDistancePlot(PlaybackSession& playback, const ObservationSession& observation,
                      const perception::Observation& o, float height, bool grid_labels) {
    constexpr double kTopM = 0.10;  // higher distances sit on the top edge: only the approach's end matters
    const int count = playback.frameCount();
    if (count < 2 || o.track.empty()) return;
    const ImU32 measured = kMeasuredColour, truth = kTruthColour, green = kThresholdColour,
                orange = IM_COL32(255, 150, 50, 255), model_colour = kModelColour;
    const double threshold = o.approachThreshold();
    const auto& model = observation.handModel();
    const ImVec2 size(ImGui::GetContentRegionAvail().x, height);
    const ImVec2 lo = ImGui::GetCursorScreenPos(), hi(lo.x + size.x, lo.y + size.y);
    ImGui::InvisibleButton("##distance_plot", size);
    const bool hovered = ImGui::IsItemHovered();
    auto x_of = [&](double frame) { return lo.x + 4.0f + (size.x - 8.0f) * float(frame / (count - 1)); };
    auto y_of = [&](double m) { return hi.y - 6.0f - (size.y - 10.0f) * float(std::clamp(m, 0.0, kTopM) / kTopM); };
    ImDrawList* draw = ImGui::GetWindowDrawList();
    draw->AddRectFilled(lo, hi, IM_COL32(22, 25, 31, 255));
    for (double m = 0.02; m < kTopM + 1e-9; m += 0.02) {  // a grid line every 2 cm
        draw->AddLine(ImVec2(lo.x, y_of(m)), ImVec2(hi.x, y_of(m)), IM_COL32(48, 53, 63, 255));
        if (!grid_labels) continue;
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


}  // namespace grasp::studio
