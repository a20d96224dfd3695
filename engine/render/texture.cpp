#include "render/texture.h"

#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "core/errors.h"
#include "render/gl.h"

namespace grasp::render {

Texture2D::~Texture2D() {
    if (id_) glDeleteTextures(1, &id_);
}

Texture2D& Texture2D::operator=(Texture2D&& other) noexcept {
    if (this != &other) {
        if (id_) glDeleteTextures(1, &id_);
        id_ = other.id_;
        width_ = other.width_;
        height_ = other.height_;
        other.id_ = 0;
    }
    return *this;
}

void Texture2D::upload(const cv::Mat& image) {
    cv::Mat bgr;
    if (image.type() == CV_8UC1) cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
    else if (image.type() == CV_8UC3) bgr = image.isContinuous() ? image : image.clone();
    else throw RenderError("render: textures take 8-bit grey or BGR images, not OpenCV type " + std::to_string(image.type()));
    if (!id_) glGenTextures(1, &id_);
    glBindTexture(GL_TEXTURE_2D, id_);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, bgr.cols, bgr.rows, 0, GL_BGR, GL_UNSIGNED_BYTE, bgr.data);
    // Nearest: thumbnails of binary silhouettes should show their pixels, not a blur.
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    width_ = bgr.cols;
    height_ = bgr.rows;
}

}  // namespace grasp::render
