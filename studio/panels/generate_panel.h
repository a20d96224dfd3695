#pragma once

#include <string>

#include "panels/panel.h"

namespace grasp::studio {

class Document;

/// Generates a demonstration with the virtual Kinect into the open project: the object, the
/// human type (those the paper demonstrates on it), the object's pose, seed, variation and noise.
/// Rendering runs one frame per UI frame with a progress bar; the result opens on the timeline.
class GeneratePanel : public Panel {
public:
    std::string id() const override { return "generate"; }
    std::string title() const override { return "Generate demonstration"; }
    explicit GeneratePanel(Document& doc) : doc_(doc) {}  ///< the project the demonstration is generated into
    void drawContents() override;

private:
    Document& doc_;
    int object_ = 3;  // index into synth::objectNames(): the mug
    int type_index_ = 0;
    int seed_ = 1;
    float pose_[3] = {0.36f, 0.0f, 0.0f};
    float variation_ = 1.0f;
    bool noise_ = true;
    int frames_ = 90;
};

}  // namespace grasp::studio
