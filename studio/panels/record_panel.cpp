#include "panels/record_panel.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>

#include <imgui.h>
#include <opencv2/imgproc.hpp>

#include "app/document.h"
#include "core/assets.h"
#include "rgbd/organized_cloud.h"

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
    ImGui::Separator();
    drawCalibration();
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
    if (const auto& last = doc_.capture.last()) {
        ImGui::Text("Last: %s, %d frames, %d dropped, %d unpaired", last->recording.filename().string().c_str(),
                    last->frames, last->stats.dropped, last->stats.unpaired);
        const std::string start = capture::stillStartAccount(*last);
        const bool warning = start.rfind("warning", 0) == 0;
        if (warning) ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.55f, 0.3f, 1.0f));
        ImGui::TextWrapped("%s", start.c_str());
        if (warning) ImGui::PopStyleColor();
    }
}

void RecordPanel::drawCalibration() {
    const rgbd::RecordingReader* open = doc_.playback.recording();
    if (!open) {
        ImGui::TextDisabled("Open a recording to calibrate its camera from a board.");
        return;
    }
    const rgbd::RecordingInfo& info = open->info();
    if (info.camera_pose_known) {
        const Eigen::Vector3d p = info.X_WC.translation();
        ImGui::Text("Camera of %s: at (%.3f, %.3f, %.3f) m in W", doc_.playback.recordingName().c_str(), p.x(), p.y(),
                    p.z());
    } else {
        ImGui::TextColored(ImVec4(1.0f, 0.55f, 0.3f, 1.0f), "Camera of %s: X_WC not known",
                           doc_.playback.recordingName().c_str());
    }
    ImGui::SetNextItemWidth(300);
    ImGui::InputText("board", board_, sizeof board_);
    if (ImGui::IsItemHovered())
        ImGui::SetTooltip("a grasp-studio-board file, in the project's folder or under assets/");
    ImGui::SameLine();
    ImGui::BeginDisabled(doc_.capture.calibrating() || doc_.capture.running());
    if (ImGui::Button("Calibrate")) doc_.startCalibration(board_);
    ImGui::EndDisabled();
    if (doc_.capture.calibrating()) ImGui::TextDisabled("calibrating...");
    const auto& last = doc_.capture.lastCalibration();
    if (!last || last->recording != open->path()) return;
    const perception::CameraCalibration& c = last->calibration;
    std::string ids;
    for (int id : c.markers_used) ids += (ids.empty() ? "" : ", ") + std::to_string(id);
    ImGui::TextWrapped(
        "Calibrated from %s: markers %s, corners %.2f px RMS; %d depth points on the markers, %.1f mm "
        "RMS; the depth moved the corners' pose %.1f mm, %.2f deg",
        last->board.filename().string().c_str(), ids.c_str(), c.reprojection_px, c.depth_points, c.plane_rms_mm,
        c.depth_shift_mm, c.depth_turn_deg);
    if (!c.markers_missing.empty() || !c.markers_rejected.empty())
        ImGui::TextDisabled("%zu markers not seen whole, %zu left out", c.markers_missing.size(),
                            c.markers_rejected.size());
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
    if (doc_.capture.running()) {
        const double mb_per_s = live.wall_seconds > 0 ? live.bytes / 1e6 / live.wall_seconds : 0.0;
        ImGui::Text("%d frames (%.1f fps), %d dropped, %d unpaired; %.1f MB on disk (%.1f MB/s)", live.frames, fps,
                    live.stats.dropped, live.stats.unpaired, live.bytes / 1e6, mb_per_s);
    } else {  // the finished run's own figures: the encoders may have been behind the last preview
        const auto& last = doc_.capture.last();
        ImGui::Text("%d frames (%.1f fps), %d dropped, %d unpaired; %.1f MB on disk", live.frames, fps,
                    live.stats.dropped, live.stats.unpaired, last ? last->bytes / 1e6 : 0.0);
    }
    if (live.color.empty()) return;
    if (live.revision != shown_revision_) {
        color_.upload(live.color);
        depth_.upload(depthPicture(live.depth_mm));
        shown_revision_ = live.revision;
    }
    const float w = (ImGui::GetContentRegionAvail().x - 16) / 3;
    const float h = w * live.color.rows / live.color.cols;
    ImGui::Image(textureId(color_), ImVec2(w, h));
    ImGui::SameLine();
    ImGui::Image(textureId(depth_), ImVec2(w, h));
    ImGui::SameLine();
    drawLiveCloud(live, w);
}

void RecordPanel::drawLiveCloud(const CaptureSession::Live& live, float width) {
    const int w = std::max(16, static_cast<int>(width)), h = w * live.color.rows / live.color.cols;
    const auto show = [&] {
        const auto texture = reinterpret_cast<ImTextureID>(
            static_cast<intptr_t>(cloud_renderer_->framebuffer().colorTexture()));
        ImGui::Image(texture, ImVec2(static_cast<float>(w), static_cast<float>(h)), ImVec2(0, 1), ImVec2(1, 0));
    };
    if (cloud_renderer_ && cloud_revision_ == live.revision) return show();
    if (!cloud_renderer_) {
        cloud_renderer_ = std::make_unique<render::Renderer>(w, h);
        cloud_ = std::make_unique<render::GpuPointCloud>();
    }
    cloud_revision_ = live.revision;
    // In W where the source knows the camera's pose; otherwise the camera upright at the origin.
    Eigen::Isometry3d X_WC = live.info.X_WC;
    if (!live.info.camera_pose_known) X_WC.linear() << 1, 0, 0, 0, 0, 1, 0, -1, 0;
    if (live.info.intrinsics.width != live.depth_mm.cols || live.info.intrinsics.height != live.depth_mm.rows) return;
    const rgbd::OrganizedCloud cloud = rgbd::depthToCloudW(live.depth_mm, live.info.intrinsics, live.info.depth_unit_m,
                                                           X_WC);
    std::vector<Eigen::Vector3f> points;
    std::vector<cv::Vec3b> colors;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (int v = 0; v < cloud.height; v += 2)
        for (int u = 0; u < cloud.width; u += 2) {
            const Eigen::Vector3f& p = cloud.at(u, v);
            if (!rgbd::OrganizedCloud::isValid(p)) continue;
            points.push_back(p);
            colors.push_back(live.color.at<cv::Vec3b>(v, u));
            centre += p.cast<double>();
        }
    if (points.empty()) return;
    cloud_->upload(points, colors);
    render::OrbitCamera orbit;
    orbit.target_W = centre / double(points.size());
    // From behind the camera, raised and to its side, so the scene's depth shows.
    const Eigen::Vector3d back = X_WC.translation() - orbit.target_W;
    orbit.yaw_deg = std::atan2(back.y(), back.x()) * 180.0 / M_PI + 35.0;
    orbit.pitch_deg = 40.0;
    orbit.distance_m = std::max(0.5, 1.3 * back.norm());
    cloud_renderer_->begin(orbit.view(w, h));
    cloud_renderer_->drawPoints(*cloud_, 2.0f);
    cloud_renderer_->drawTriad(X_WC, 0.1f);
    cloud_renderer_->finish();
    show();
}

}  // namespace grasp::studio
