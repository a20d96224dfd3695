// The 3D renderer of the studio and of every file it writes: point clouds, meshes, lines, boxes,
// triads and a ground grid, drawn through a CameraView into a Framebuffer it owns.
// All geometry is given in W; colours are RGB in [0, 1].
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "geometry/triangle_mesh.h"
#include "render/camera.h"
#include "render/framebuffer.h"

namespace grasp::render {

/// A point cloud uploaded to the GPU once and drawn many times.
class GpuPointCloud {
public:
    GpuPointCloud();
    ~GpuPointCloud();
    GpuPointCloud(const GpuPointCloud&) = delete;
    GpuPointCloud& operator=(const GpuPointCloud&) = delete;
    /// Points in W (NaN points are skipped) and one 8-bit BGR colour each (cv::Vec3b order).
    void upload(const std::vector<Eigen::Vector3f>& points_W, const std::vector<cv::Vec3b>& colors_bgr);
    int size() const { return count_; }
    unsigned vao() const { return vao_; }

private:
    unsigned vao_ = 0, vbo_ = 0;
    int count_ = 0;
};

/// A triangle mesh uploaded to the GPU, optionally with a texture (8-bit BGR, row 0 at the top,
/// sampled at the mesh's uvs and multiplied with its vertex colours).
class GpuMesh {
public:
    explicit GpuMesh(const geometry::TriangleMesh& mesh, const cv::Mat& texture_bgr = cv::Mat());
    ~GpuMesh();
    GpuMesh(const GpuMesh&) = delete;
    GpuMesh& operator=(const GpuMesh&) = delete;
    unsigned vao() const { return vao_; }
    int indexCount() const { return index_count_; }
    unsigned texture() const { return texture_; }

private:
    unsigned vao_ = 0, vbo_ = 0, ebo_ = 0, texture_ = 0;
    int index_count_ = 0;
};

struct LineVertex {
    Eigen::Vector3f p_W;
    Eigen::Vector3f color;
};

class Renderer {
public:
    /// Needs a current GL 3.3 core context. Size in pixels.
    Renderer(int width, int height);
    ~Renderer();
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    /// Starts a frame seen through `view` (the framebuffer takes the view's image size) and clears it.
    void begin(const CameraView& view, const Eigen::Vector3f& background = {0.11f, 0.12f, 0.14f});
    /// Overlays (tracks, boxes) drawn with the depth test off stay visible through the cloud; the
    /// linear depth still records their z_C.
    void setDepthTest(bool enabled);
    /// Waits for the GPU so read-backs and timings see the finished frame.
    void finish();

    void drawPoints(const GpuPointCloud& cloud, float point_size_px = 2.0f);
    /// `lit`: Lambert shading from a light at the camera; otherwise flat vertex colour.
    void drawMesh(const GpuMesh& mesh, const Eigen::Isometry3d& X_WM,
                  const Eigen::Vector3f& tint = Eigen::Vector3f::Ones(), bool lit = true);
    /// Draws the mesh in exactly `color` (no shading, no texture, no vertex colours): for label passes.
    void drawMeshFlat(const GpuMesh& mesh, const Eigen::Isometry3d& X_WM, const Eigen::Vector3f& color);
    /// Segments: vertices taken in pairs.
    void drawLines(const std::vector<LineVertex>& segments);
    void drawPolyline(const std::vector<Eigen::Vector3f>& points_W, const Eigen::Vector3f& color);
    /// A box of edge lengths `size` (metres) centred on frame B's origin.
    void drawBoxWire(const Eigen::Isometry3d& X_WB, const Eigen::Vector3f& size, const Eigen::Vector3f& color);
    void drawBoxSolid(const Eigen::Isometry3d& X_WB, const Eigen::Vector3f& size, const Eigen::Vector3f& color);
    /// x red, y green, z blue, each `length_m` long.
    void drawTriad(const Eigen::Isometry3d& X_WF, float length_m = 0.1f);
    /// Square grid on the plane z_W = `height_m`, centred on (cx, cy).
    void drawGrid(float height_m = 0.f, float half_extent_m = 1.f, float spacing_m = 0.1f,
                  const Eigen::Vector2f& center_xy = Eigen::Vector2f::Zero(),
                  const Eigen::Vector3f& color = {0.35f, 0.37f, 0.40f});

    const Framebuffer& framebuffer() const { return fb_; }
    const CameraView& view() const { return view_; }
    cv::Mat readColor() const { return fb_.readColor(); }
    /// Metres along z_C per pixel; 0 where nothing was drawn.
    cv::Mat readDepth() const { return fb_.readLinearDepth(); }

private:
    struct Programs;
    void useCommon(unsigned program, const Eigen::Matrix4f& model) const;

    Framebuffer fb_;
    CameraView view_;
    std::unique_ptr<Programs> programs_;
    std::unique_ptr<GpuMesh> unit_cube_;
    unsigned line_vao_ = 0, line_vbo_ = 0;
};

}  // namespace grasp::render
