#pragma once

#include <memory>
#include <string>

#include "app/capture_session.h"
#include "panels/panel.h"
#include "render/renderer.h"
#include "render/texture.h"

namespace grasp::studio {

class Document;

/// Records a demonstration into the open project from a source (the ROS camera topics, a Kinect
/// through libfreenect, an OpenNI2 device, or a recording replayed at its rate), with the live colour
/// and depth, the frame counter and what the source lost; imports a bag or folder the same way. The
/// new recording is added to the project and opened on the timeline once it is whole. Also calibrates
/// the open recording's camera pose from a board of markers.
class RecordPanel : public Panel {
public:
    explicit RecordPanel(Document& doc) : doc_(doc) {}  ///< the project recorded into
    std::string id() const override { return "record"; }
    std::string title() const override { return "Record"; }
    void drawContents() override;

private:
    void drawLive();
    void drawStartControls();
    void drawCalibration();
    /// The live frame's points in 3D, seen from above and beside the camera.
    void drawLiveCloud(const CaptureSession::Live& live, float width);

    Document& doc_;
    char source_[512] = "ros";
    char name_[128] = "demonstration";
    char import_path_[512] = "";
    int max_frames_ = 0;
    char board_[512] = "boards/hiro_table.json";
    render::Texture2D color_, depth_;
    int shown_revision_ = -1;
    std::unique_ptr<render::Renderer> cloud_renderer_;
    std::unique_ptr<render::GpuPointCloud> cloud_;
    int cloud_revision_ = -1;
};

}  // namespace grasp::studio
