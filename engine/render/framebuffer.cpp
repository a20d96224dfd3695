#include "render/framebuffer.h"

#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "core/errors.h"
#include "render/gl.h"

namespace grasp::render {

Framebuffer::Framebuffer(int width, int height, bool with_linear_depth)
    : width_(width), height_(height), with_linear_depth_(with_linear_depth) {
    allocate();
}

Framebuffer::~Framebuffer() { release(); }

void Framebuffer::resize(int width, int height) {
    if (width == width_ && height == height_) return;
    release();
    width_ = width;
    height_ = height;
    allocate();
}

void Framebuffer::allocate() {
    if (width_ < 1 || height_ < 1)
        throw RenderError("render: a framebuffer of " + std::to_string(width_) + "x" + std::to_string(height_) +
                          " pixels (both sides must be at least 1)");
    glGenFramebuffers(1, &fbo_);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);

    glGenTextures(1, &color_tex_);
    glBindTexture(GL_TEXTURE_2D, color_tex_);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, width_, height_, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, color_tex_, 0);

    if (with_linear_depth_) {
        glGenTextures(1, &depth_tex_);
        glBindTexture(GL_TEXTURE_2D, depth_tex_);
        glTexImage2D(GL_TEXTURE_2D, 0, GL_R32F, width_, height_, 0, GL_RED, GL_FLOAT, nullptr);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_TEXTURE_2D, depth_tex_, 0);
        const GLenum buffers[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
        glDrawBuffers(2, buffers);
    } else {
        const GLenum buffers[] = {GL_COLOR_ATTACHMENT0};
        glDrawBuffers(1, buffers);
    }

    glGenRenderbuffers(1, &depth_rb_);
    glBindRenderbuffer(GL_RENDERBUFFER, depth_rb_);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, width_, height_);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_rb_);

    const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    if (status != GL_FRAMEBUFFER_COMPLETE)
        throw RenderError("render: the driver does not complete a " + std::to_string(width_) + "x" +
                          std::to_string(height_) + " framebuffer (status " + std::to_string(status) + ")");
}

void Framebuffer::release() {
    if (depth_rb_) glDeleteRenderbuffers(1, &depth_rb_);
    if (depth_tex_) glDeleteTextures(1, &depth_tex_);
    if (color_tex_) glDeleteTextures(1, &color_tex_);
    if (fbo_) glDeleteFramebuffers(1, &fbo_);
    fbo_ = color_tex_ = depth_tex_ = depth_rb_ = 0;
}

void Framebuffer::bind() const {
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glViewport(0, 0, width_, height_);
}

void Framebuffer::clear(float r, float g, float b) const {
    bind();
    const float color[] = {r, g, b, 1.0f};
    glClearBufferfv(GL_COLOR, 0, color);
    if (with_linear_depth_) {
        const float zero[] = {0.f, 0.f, 0.f, 0.f};
        glClearBufferfv(GL_COLOR, 1, zero);
    }
    const float far = 1.0f;
    glClearBufferfv(GL_DEPTH, 0, &far);
}

cv::Mat Framebuffer::readColor() const {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    cv::Mat rgba(height_, width_, CV_8UC4);
    glReadPixels(0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data);
    cv::Mat bgr;
    cv::cvtColor(rgba, bgr, cv::COLOR_RGBA2BGR);
    cv::flip(bgr, bgr, 0);  // GL's row 0 is the bottom
    return bgr;
}

cv::Mat Framebuffer::readLinearDepth() const {
    if (!with_linear_depth_) throw std::logic_error("this framebuffer has no linear depth attachment");
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
    glReadBuffer(GL_COLOR_ATTACHMENT1);
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    cv::Mat depth(height_, width_, CV_32FC1);
    glReadPixels(0, 0, width_, height_, GL_RED, GL_FLOAT, depth.data);
    cv::flip(depth, depth, 0);
    return depth;
}

}  // namespace grasp::render
