#include "panels/record_panel.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>

#include <imgui.h>
#include <opencv2/imgproc.hpp>

#include "app/document.h"

namespace grasp::studio {

namespace {

ImTextureID textureId(const render::Texture2D& t) {
    return reinterpret_cast<ImTextureID>(static_cast<intptr_t>(t.id()));
}

// Depth as a picture: near is bright, no reading black (0.4 m .. 2.5 m over the grey range).
cv::Mat depthPicture(const cv::Mat& depth_mm) {
    cv::Mat grey(depth_mm.size(), CV_8UC1, cv::Scalar(0));
    for (int y = 0; y < depth_mm.rows; ++y)
        for (int x = 0; x < depth_mm.cols; ++x) {
            const int mm = depth_mm.at<std::uint16_t>(y, x);
            if (mm > 0)
                grey.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(std::clamp(255 - (mm - 400) / 8, 30, 255));
        }
    cv::Mat bgr;
    cv::applyColorMap(grey, bgr, cv::COLORMAP_BONE);
    return bgr;
}

}  // namespace

void RecordPanel::drawContents() {
    const bool has_project = doc_.project().has_value();
    if (!has_project) {
        ImGui::TextDisabled("Open a project to record into it.");
        return;
    }
    if (doc_.capture.running()) {
        drawLive();
        return;
    }
    drawStartControls();
    if (doc_.capture.live().frames > 0) drawLive();
}

void RecordPanel::drawStartControls() {
    ImGui::TextWrapped(
        "Source: ros (the openni_launch topics on ROS_MASTER_URI), freenect, openni2, or replay:FOLDER. Keep "
        "your hand out of view for the first second: those frames are the scene the hand is found against.");
    ImGui::SetNextItemWidth(360);
    ImGui::InputText("source", source_, sizeof source_);
    ImGui::SameLine();
    if (ImGui::Button("Replay the open recording") && doc_.playback.recording())
        std::snprintf(source_, sizeof source_, "replay:%s", doc_.playback.recording()->path().c_str());
    ImGui::SetNextItemWidth(200);
    ImGui::InputText("name", name_, sizeof name_);
    ImGui::SameLine();
    ImGui::SetNextItemWidth(100);
    ImGui::InputInt("frames (0: until Stop)", &max_frames_, 30);
    if (ImGui::Button("Start recording")) doc_.startRecording(source_, name_, max_frames_);
    ImGui::Separator();
    ImGui::SetNextItemWidth(360);
    ImGui::InputText("bag, TUM or PCD folder", import_path_, sizeof import_path_);
    ImGui::SameLine();
    if (ImGui::Button("Import")) doc_.startImport(import_path_, name_);
    if (const auto& last = doc_.capture.last())
        ImGui::Text("Last: %s, %d frames, %d dropped, %d unpaired", last->recording.filename().string().c_str(),
                    last->frames, last->stats.dropped, last->stats.unpaired);
}

void RecordPanel::drawLive() {
    const CaptureSession::Live live = doc_.capture.live();
    if (doc_.capture.running()) {
        ImGui::Text("Recording %s into %s", doc_.capture.source().c_str(),
                    doc_.capture.target().filename().string().c_str());
        if (ImGui::Button("Stop")) doc_.capture.stop();
        ImGui::SameLine();
    }
    const double fps = live.seconds > 0 ? (live.frames - 1) / live.seconds : 0.0;
    ImGui::Text("%d frames (%.1f fps), %d dropped, %d unpaired", live.frames, fps, live.stats.dropped,
                live.stats.unpaired);
    if (live.color.empty()) return;
    if (live.revision != shown_revision_) {
        color_.upload(live.color);
        depth_.upload(depthPicture(live.depth_mm));
        shown_revision_ = live.revision;
    }
    const float w = (ImGui::GetContentRegionAvail().x - 8) / 2;
    const float h = w * live.color.rows / live.color.cols;
    ImGui::Image(textureId(color_), ImVec2(w, h));
    ImGui::SameLine();
    ImGui::Image(textureId(depth_), ImVec2(w, h));
}

}  // namespace grasp::studio
