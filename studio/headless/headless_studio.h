// The full studio UI with no display: ImGui's OpenGL3 renderer on an EGL context, drawing into a
// framebuffer of a fixed size, with a fixed frame time and no platform backend.
#pragma once

#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "app/document.h"

namespace grasp::render {
class GlContext;
class Framebuffer;
}  // namespace grasp::render

namespace grasp::studio {

class StudioUi;

struct HeadlessOptions {
    int width = 1280;  ///< window size, pixels
    int height = 800;
    double frame_time_s = 1.0 / 30.0;
};

class HeadlessStudio {
public:
    /// Creates the EGL context and ImGui. Throws UnavailableError when EGL is not available.
    explicit HeadlessStudio(const HeadlessOptions& options = {});
    ~HeadlessStudio();
    HeadlessStudio(const HeadlessStudio&) = delete;
    HeadlessStudio& operator=(const HeadlessStudio&) = delete;

    Document& document() { return doc_; }
    StudioUi& ui() { return *ui_; }
    const HeadlessOptions& options() const { return options_; }

    /// Runs `n` whole UI frames (layout, 3D view, ImGui draw into the window framebuffer).
    void renderFrames(int n = 1);
    /// Holds `key` ("space", "left", "right", "home", "end", a digit or letter, or "ctrl+" one of
    /// those) down for one frame, then releases it.
    /// Throws InputError for an unknown key name.
    void pressKey(const std::string& key);
    /// Clicks the left mouse button at (x, y), pixels from the window's top-left.
    void click(float x, float y);
    /// The whole window as the last frame drew it (CV_8UC3, BGR).
    cv::Mat screenshotWindow() const;
    /// Only the 3D view's framebuffer, as the last frame drew it.
    cv::Mat screenshotView() const;
    /// "egl: <vendor>, <renderer>, OpenGL <version>".
    std::string glDescription() const;

private:
    HeadlessOptions options_;
    std::unique_ptr<render::GlContext> context_;
    std::unique_ptr<render::Framebuffer> window_fb_;
    Document doc_;
    std::unique_ptr<StudioUi> ui_;
};

}  // namespace grasp::studio
