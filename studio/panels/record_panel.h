#pragma once

#include <string>

#include "panels/panel.h"
#include "render/texture.h"

namespace grasp::studio {

class Document;

/// Records a demonstration into the open project from a source (the ROS camera topics, a Kinect
/// through libfreenect, an OpenNI2 device, or a recording replayed at its rate), with the live colour
/// and depth, the frame counter and what the source lost; imports a bag or folder the same way. The
/// new recording is added to the project and opened on the timeline once it is whole.
class RecordPanel : public Panel {
public:
    explicit RecordPanel(Document& doc) : doc_(doc) {}  ///< the project recorded into
    std::string id() const override { return "record"; }
    std::string title() const override { return "Record"; }
    void drawContents() override;

private:
    void drawLive();
    void drawStartControls();

    Document& doc_;
    char source_[512] = "ros";
    char name_[128] = "demonstration";
    char import_path_[512] = "";
    int max_frames_ = 0;
    render::Texture2D color_, depth_;
    int shown_revision_ = -1;
};

}  // namespace grasp::studio
