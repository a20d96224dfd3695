// A 2D texture for images shown in the studio (thumbnails, pictures of reports).
#pragma once

#include <opencv2/core.hpp>

namespace grasp::render {

class Texture2D {
public:
    Texture2D() = default;
    /// Needs a current GL context. 8-bit grey or BGR images; row 0 at the top.
    explicit Texture2D(const cv::Mat& image) { upload(image); }
    ~Texture2D();
    Texture2D(Texture2D&& other) noexcept : id_(other.id_), width_(other.width_), height_(other.height_) {
        other.id_ = 0;
    }
    Texture2D& operator=(Texture2D&& other) noexcept;
    Texture2D(const Texture2D&) = delete;
    Texture2D& operator=(const Texture2D&) = delete;

    void upload(const cv::Mat& image);
    unsigned id() const { return id_; }
    int width() const { return width_; }
    int height() const { return height_; }

private:
    unsigned id_ = 0;
    int width_ = 0, height_ = 0;
};

}  // namespace grasp::render
