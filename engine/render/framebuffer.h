// An offscreen framebuffer the renderer owns: RGBA8 colour, optionally an R32F attachment holding
// the linear metric depth z_C, and a depth buffer. Screenshots read back from here, and the studio
// shows the colour texture inside a panel, so what is saved is exactly what the operator sees.
#pragma once

#include <opencv2/core.hpp>

namespace grasp::render {

class Framebuffer {
public:
    /// Needs a current GL context. Sizes in pixels.
    Framebuffer(int width, int height, bool with_linear_depth);
    ~Framebuffer();
    Framebuffer(const Framebuffer&) = delete;
    Framebuffer& operator=(const Framebuffer&) = delete;

    void resize(int width, int height);
    int width() const { return width_; }
    int height() const { return height_; }
    /// Binds for drawing and sets the viewport to the whole buffer.
    void bind() const;
    /// Clears colour to `rgb` (0..1), linear depth to 0 (no reading) and the depth buffer to far.
    void clear(float r, float g, float b) const;

    /// CV_8UC3 in BGR order, row 0 at the top (as PNGs and cv::Mat expect).
    cv::Mat readColor() const;
    /// CV_32FC1, metres along the camera's z axis; 0 where nothing was drawn.
    cv::Mat readLinearDepth() const;
    unsigned colorTexture() const { return color_tex_; }

private:
    void allocate();
    void release();

    int width_, height_;
    bool with_linear_depth_;
    unsigned fbo_ = 0, color_tex_ = 0, depth_tex_ = 0, depth_rb_ = 0;
};

}  // namespace grasp::render
