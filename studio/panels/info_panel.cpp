#include "panels/info_panel.h"

#include <algorithm>
#include <filesystem>

#include <imgui.h>

#include "app/document.h"
#include "core/errors.h"

namespace grasp::studio {
void InfoPanel::drawContents() {
    if (doc_.project()) {
        const auto& p = *doc_.project();
        ImGui::Text("Project  %s", p.name.c_str());
        for (const auto& entry : p.recordings) {
            const bool exists = std::filesystem::exists(entry.path / "recording.json");
            const bool open = entry.name == doc_.playback.recordingName();
            if (!exists) ImGui::BeginDisabled();
            if (ImGui::Selectable(entry.name.c_str(), open) && !open) {
                try {
                    doc_.openRecording(entry.name);
                } catch (const InputError& e) {
                    doc_.log.error(e.what());
                }
            }
            if (!exists) ImGui::EndDisabled();
        }
        ImGui::Separator();
    }
    const auto* rec = doc_.playback.recording();
    if (!rec) {
        ImGui::TextDisabled("No recording open.");
        return;
    }
    const auto& info = rec->info();
    ImGui::Text("Recording  %s", doc_.playback.recordingName().c_str());
    ImGui::Text("source     %s", info.source.c_str());
    ImGui::Text("frames     %d at %.1f fps", info.frame_count, info.fps);
    ImGui::Text("image      %d x %d", info.intrinsics.width, info.intrinsics.height);
    ImGui::Text("fx, fy     %.1f, %.1f", info.intrinsics.fx, info.intrinsics.fy);
    ImGui::Text("cx, cy     %.1f, %.1f", info.intrinsics.cx, info.intrinsics.cy);
    if (info.camera_pose_known) {
        const Eigen::Vector3d p = info.X_WC.translation();
        ImGui::Text("p_WC       %.3f, %.3f, %.3f m", p.x(), p.y(), p.z());
        const Eigen::Vector3d z = info.X_WC.linear().col(2);
        ImGui::Text("z_C in W   %.3f, %.3f, %.3f", z.x(), z.y(), z.z());
    } else {
        // Nothing can be placed on the table without it (docs/capture.md says how to give it).
        ImGui::TextColored(ImVec4(1.0f, 0.7f, 0.3f, 1.0f), "X_WC       not known: observe refuses it");
    }
    ImGui::Separator();
    if (!doc_.playback.frame()) return;
    const auto& frame = *doc_.playback.frame();
    if (facts_revision_ != doc_.playback.frameRevision()) {
        valid_depth_ = 0;
        depth_lo_mm_ = 0xffff;
        depth_hi_mm_ = 0;
        for (int v = 0; v < frame.depth_mm.rows; ++v) {
            const auto* row = frame.depth_mm.ptr<std::uint16_t>(v);
            for (int u = 0; u < frame.depth_mm.cols; ++u) {
                if (!row[u]) continue;
                ++valid_depth_;
                depth_lo_mm_ = std::min(depth_lo_mm_, row[u]);
                depth_hi_mm_ = std::max(depth_hi_mm_, row[u]);
            }
        }
        facts_revision_ = doc_.playback.frameRevision();
    }
    const double total = double(frame.depth_mm.rows) * frame.depth_mm.cols;
    ImGui::Text("Frame %d", frame.index);
    ImGui::Text("depth readings  %.1f %%", 100.0 * valid_depth_ / total);
    if (valid_depth_) ImGui::Text("depth range     %.3f .. %.3f m", depth_lo_mm_ / 1000.0, depth_hi_mm_ / 1000.0);
}

}  // namespace grasp::studio
