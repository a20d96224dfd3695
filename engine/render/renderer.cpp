#include "render/renderer.h"

#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>

#include "core/errors.h"
#include "render/gl.h"

namespace grasp::render {
namespace {

// Every program writes the colour and, to attachment 1, the linear depth z_C of the fragment.
constexpr const char* kPointsVs = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec4 a_color;
uniform mat4 u_view;
uniform mat4 u_proj;
uniform mat4 u_model;
uniform float u_point_size;
out vec3 v_color;
out float v_depth;
void main() {
    vec4 eye = u_view * u_model * vec4(a_pos, 1.0);
    v_depth = -eye.z;
    v_color = a_color.rgb;
    gl_PointSize = u_point_size;
    gl_Position = u_proj * eye;
})";

constexpr const char* kFlatFs = R"(#version 330 core
in vec3 v_color;
in float v_depth;
layout(location = 0) out vec4 o_color;
layout(location = 1) out float o_depth;
void main() {
    o_color = vec4(v_color, 1.0);
    o_depth = v_depth;
})";

constexpr const char* kMeshVs = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec3 a_color;
layout(location = 3) in vec2 a_uv;
uniform mat4 u_view;
uniform mat4 u_proj;
uniform mat4 u_model;
out vec3 v_color;
out vec2 v_uv;
out vec3 v_normal_eye;
out vec3 v_pos_eye;
out float v_depth;
void main() {
    vec4 eye = u_view * u_model * vec4(a_pos, 1.0);
    v_pos_eye = eye.xyz;
    v_normal_eye = mat3(u_view * u_model) * a_normal;
    v_depth = -eye.z;
    v_color = a_color;
    v_uv = a_uv;
    gl_Position = u_proj * eye;
})";

// Headlight Lambert shading, two-sided so open meshes read well from behind.
constexpr const char* kMeshFs = R"(#version 330 core
in vec3 v_color;
in vec2 v_uv;
in vec3 v_normal_eye;
in vec3 v_pos_eye;
in float v_depth;
uniform vec3 u_tint;
uniform int u_lit;
uniform int u_has_texture;
uniform int u_flat;
uniform sampler2D u_texture;
layout(location = 0) out vec4 o_color;
layout(location = 1) out float o_depth;
void main() {
    vec3 base = v_color * u_tint;
    if (u_has_texture != 0) base *= texture(u_texture, v_uv).rgb;
    float shade = 1.0;
    if (u_lit != 0) {
        vec3 n = normalize(v_normal_eye);
        vec3 to_eye = normalize(-v_pos_eye);
        shade = 0.3 + 0.7 * abs(dot(n, to_eye));
    }
    o_color = u_flat != 0 ? vec4(u_tint, 1.0) : vec4(base * shade, 1.0);
    o_depth = v_depth;
})";

unsigned compile(GLenum type, const char* source) {
    const unsigned shader = glCreateShader(type);
    glShaderSource(shader, 1, &source, nullptr);
    glCompileShader(shader);
    GLint ok = 0;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[2048];
        glGetShaderInfoLog(shader, sizeof(log), nullptr, log);
        throw RenderError(std::string("render: a shader does not compile on this GL: ") + log);
    }
    return shader;
}

unsigned link(const char* vs, const char* fs) {
    const unsigned program = glCreateProgram();
    const unsigned v = compile(GL_VERTEX_SHADER, vs), f = compile(GL_FRAGMENT_SHADER, fs);
    glAttachShader(program, v);
    glAttachShader(program, f);
    glLinkProgram(program);
    glDeleteShader(v);
    glDeleteShader(f);
    GLint ok = 0;
    glGetProgramiv(program, GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[2048];
        glGetProgramInfoLog(program, sizeof(log), nullptr, log);
        throw RenderError(std::string("render: a shader program does not link on this GL: ") + log);
    }
    return program;
}

struct PackedPoint {
    float x, y, z;
    std::uint8_t r, g, b, a;
};

}  // namespace

struct Renderer::Programs {
    unsigned points = link(kPointsVs, kFlatFs);
    unsigned mesh = link(kMeshVs, kMeshFs);
    ~Programs() {
        glDeleteProgram(points);
        glDeleteProgram(mesh);
    }
};

GpuPointCloud::GpuPointCloud() {
    glGenVertexArrays(1, &vao_);
    glGenBuffers(1, &vbo_);
    glBindVertexArray(vao_);
    glBindBuffer(GL_ARRAY_BUFFER, vbo_);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(PackedPoint), nullptr);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(PackedPoint),
                          reinterpret_cast<void*>(offsetof(PackedPoint, r)));
    glBindVertexArray(0);
}

GpuPointCloud::~GpuPointCloud() {
    glDeleteBuffers(1, &vbo_);
    glDeleteVertexArrays(1, &vao_);
}

void GpuPointCloud::upload(const std::vector<Eigen::Vector3f>& points_W, const std::vector<cv::Vec3b>& colors_bgr) {
    if (points_W.size() != colors_bgr.size()) throw RenderError("render: a point cloud of " + std::to_string(points_W.size()) + " points has " +
                          std::to_string(colors_bgr.size()) + " colours");
    std::vector<PackedPoint> packed;
    packed.reserve(points_W.size());
    for (size_t i = 0; i < points_W.size(); ++i) {
        const auto& p = points_W[i];
        if (!std::isfinite(p.z())) continue;
        const auto& c = colors_bgr[i];
        packed.push_back({p.x(), p.y(), p.z(), c[2], c[1], c[0], 255});
    }
    count_ = static_cast<int>(packed.size());
    glBindBuffer(GL_ARRAY_BUFFER, vbo_);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(packed.size() * sizeof(PackedPoint)), packed.data(),
                 GL_DYNAMIC_DRAW);
}

GpuMesh::GpuMesh(const geometry::TriangleMesh& mesh, const cv::Mat& texture_bgr) {
    constexpr int kFloats = 11;  // position, normal, colour, uv
    std::vector<float> interleaved;
    interleaved.reserve(mesh.vertices.size() * kFloats);
    const bool has_normals = mesh.normals.size() == mesh.vertices.size();
    const bool has_colors = mesh.colors.size() == mesh.vertices.size();
    const bool has_uvs = mesh.uvs.size() == mesh.vertices.size();
    for (size_t i = 0; i < mesh.vertices.size(); ++i) {
        const Eigen::Vector3f n = has_normals ? mesh.normals[i] : Eigen::Vector3f::UnitZ();
        const Eigen::Vector3f c = has_colors ? mesh.colors[i] : Eigen::Vector3f::Constant(0.8f);
        const Eigen::Vector2f uv = has_uvs ? mesh.uvs[i] : Eigen::Vector2f::Zero();
        interleaved.insert(interleaved.end(), {mesh.vertices[i].x(), mesh.vertices[i].y(), mesh.vertices[i].z(), n.x(),
                                               n.y(), n.z(), c.x(), c.y(), c.z(), uv.x(), uv.y()});
    }
    if (!texture_bgr.empty()) {
        if (texture_bgr.type() != CV_8UC3) throw RenderError("render: mesh textures must be 8-bit BGR images");
        const cv::Mat tex = texture_bgr.isContinuous() ? texture_bgr : texture_bgr.clone();
        glGenTextures(1, &texture_);
        glBindTexture(GL_TEXTURE_2D, texture_);
        glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
        glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, tex.cols, tex.rows, 0, GL_BGR, GL_UNSIGNED_BYTE, tex.data);
        glGenerateMipmap(GL_TEXTURE_2D);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    }
    index_count_ = static_cast<int>(mesh.triangles.size() * 3);
    glGenVertexArrays(1, &vao_);
    glGenBuffers(1, &vbo_);
    glGenBuffers(1, &ebo_);
    glBindVertexArray(vao_);
    glBindBuffer(GL_ARRAY_BUFFER, vbo_);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(interleaved.size() * sizeof(float)), interleaved.data(),
                 GL_STATIC_DRAW);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo_);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh.triangles.size() * 3 * sizeof(std::uint32_t)),
                 mesh.triangles.data(), GL_STATIC_DRAW);
    for (int a = 0; a < 4; ++a) {
        glEnableVertexAttribArray(a);
        glVertexAttribPointer(a, a < 3 ? 3 : 2, GL_FLOAT, GL_FALSE, kFloats * sizeof(float),
                              reinterpret_cast<void*>(a * 3 * sizeof(float)));
    }
    glBindVertexArray(0);
}

GpuMesh::~GpuMesh() {
    if (texture_) glDeleteTextures(1, &texture_);
    glDeleteBuffers(1, &ebo_);
    glDeleteBuffers(1, &vbo_);
    glDeleteVertexArrays(1, &vao_);
}

Renderer::Renderer(int width, int height)
    : fb_(width, height, true), programs_(std::make_unique<Programs>()),
      unit_cube_(std::make_unique<GpuMesh>(geometry::makeBox(Eigen::Vector3f::Ones()))) {
    glGenVertexArrays(1, &line_vao_);
    glGenBuffers(1, &line_vbo_);
    glBindVertexArray(line_vao_);
    glBindBuffer(GL_ARRAY_BUFFER, line_vbo_);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(LineVertex), nullptr);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(LineVertex),
                          reinterpret_cast<void*>(offsetof(LineVertex, color)));
    glBindVertexArray(0);
    view_.intrinsics.width = width;
    view_.intrinsics.height = height;
}

Renderer::~Renderer() {
    glDeleteBuffers(1, &line_vbo_);
    glDeleteVertexArrays(1, &line_vao_);
}

void Renderer::begin(const CameraView& view, const Eigen::Vector3f& background) {
    view_ = view;
    fb_.resize(view.intrinsics.width, view.intrinsics.height);
    fb_.clear(background.x(), background.y(), background.z());
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDisable(GL_BLEND);
    glDisable(GL_CULL_FACE);
    glDisable(GL_SCISSOR_TEST);
    glEnable(GL_PROGRAM_POINT_SIZE);
}

void Renderer::finish() { glFinish(); }

void Renderer::setDepthTest(bool enabled) {
    if (enabled) glEnable(GL_DEPTH_TEST);
    else glDisable(GL_DEPTH_TEST);
}

void Renderer::useCommon(unsigned program, const Eigen::Matrix4f& model) const {
    glUseProgram(program);
    const Eigen::Matrix4f view = view_.viewMatrix(), proj = view_.projectionMatrix();
    glUniformMatrix4fv(glGetUniformLocation(program, "u_view"), 1, GL_FALSE, view.data());
    glUniformMatrix4fv(glGetUniformLocation(program, "u_proj"), 1, GL_FALSE, proj.data());
    glUniformMatrix4fv(glGetUniformLocation(program, "u_model"), 1, GL_FALSE, model.data());
}

void Renderer::drawPoints(const GpuPointCloud& cloud, float point_size_px) {
    if (cloud.size() == 0) return;
    useCommon(programs_->points, Eigen::Matrix4f::Identity());
    glUniform1f(glGetUniformLocation(programs_->points, "u_point_size"), point_size_px);
    glBindVertexArray(cloud.vao());
    glDrawArrays(GL_POINTS, 0, cloud.size());
    glBindVertexArray(0);
}

void Renderer::drawMesh(const GpuMesh& mesh, const Eigen::Isometry3d& X_WM, const Eigen::Vector3f& tint, bool lit) {
    useCommon(programs_->mesh, X_WM.matrix().cast<float>());
    glUniform3f(glGetUniformLocation(programs_->mesh, "u_tint"), tint.x(), tint.y(), tint.z());
    glUniform1i(glGetUniformLocation(programs_->mesh, "u_lit"), lit ? 1 : 0);
    glUniform1i(glGetUniformLocation(programs_->mesh, "u_has_texture"), mesh.texture() ? 1 : 0);
    glUniform1i(glGetUniformLocation(programs_->mesh, "u_flat"), 0);
    if (mesh.texture()) {
        glActiveTexture(GL_TEXTURE0);
        glBindTexture(GL_TEXTURE_2D, mesh.texture());
        glUniform1i(glGetUniformLocation(programs_->mesh, "u_texture"), 0);
    }
    glBindVertexArray(mesh.vao());
    glDrawElements(GL_TRIANGLES, mesh.indexCount(), GL_UNSIGNED_INT, nullptr);
    glBindVertexArray(0);
}

void Renderer::drawMeshFlat(const GpuMesh& mesh, const Eigen::Isometry3d& X_WM, const Eigen::Vector3f& color) {
    useCommon(programs_->mesh, X_WM.matrix().cast<float>());
    glUniform3f(glGetUniformLocation(programs_->mesh, "u_tint"), color.x(), color.y(), color.z());
    glUniform1i(glGetUniformLocation(programs_->mesh, "u_lit"), 0);
    glUniform1i(glGetUniformLocation(programs_->mesh, "u_has_texture"), 0);
    glUniform1i(glGetUniformLocation(programs_->mesh, "u_flat"), 1);
    glBindVertexArray(mesh.vao());
    glDrawElements(GL_TRIANGLES, mesh.indexCount(), GL_UNSIGNED_INT, nullptr);
    glBindVertexArray(0);
}

void Renderer::drawLines(const std::vector<LineVertex>& segments) {
    if (segments.size() < 2) return;
    useCommon(programs_->points, Eigen::Matrix4f::Identity());
    glUniform1f(glGetUniformLocation(programs_->points, "u_point_size"), 1.0f);
    glBindVertexArray(line_vao_);
    glBindBuffer(GL_ARRAY_BUFFER, line_vbo_);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(segments.size() * sizeof(LineVertex)), segments.data(),
                 GL_STREAM_DRAW);
    glDrawArrays(GL_LINES, 0, static_cast<GLsizei>(segments.size() & ~size_t{1}));
    glBindVertexArray(0);
}

void Renderer::drawPolyline(const std::vector<Eigen::Vector3f>& points_W, const Eigen::Vector3f& color) {
    std::vector<LineVertex> segments;
    for (size_t i = 1; i < points_W.size(); ++i) {
        segments.push_back({points_W[i - 1], color});
        segments.push_back({points_W[i], color});
    }
    drawLines(segments);
}

void Renderer::drawBoxWire(const Eigen::Isometry3d& X_WB, const Eigen::Vector3f& size, const Eigen::Vector3f& color) {
    const Eigen::Vector3d h = 0.5 * size.cast<double>();
    auto corner = [&](int i) {
        const Eigen::Vector3d p((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
        return Eigen::Vector3f((X_WB * p).cast<float>());
    };
    std::vector<LineVertex> segments;
    for (int i = 0; i < 8; ++i) {
        for (int bit : {1, 2, 4}) {
            if (!(i & bit)) {  // each edge once: from the corner with the bit clear
                segments.push_back({corner(i), color});
                segments.push_back({corner(i | bit), color});
            }
        }
    }
    drawLines(segments);
}

void Renderer::drawBoxSolid(const Eigen::Isometry3d& X_WB, const Eigen::Vector3f& size, const Eigen::Vector3f& color) {
    Eigen::Isometry3d X = X_WB;
    X.linear() = X_WB.linear() * size.cast<double>().asDiagonal();
    // Scaling breaks the normals' length only, and the shader normalises them.
    drawMesh(*unit_cube_, X, color, true);
}

void Renderer::drawTriad(const Eigen::Isometry3d& X_WF, float length_m) {
    const Eigen::Vector3f o = X_WF.translation().cast<float>();
    std::vector<LineVertex> segments;
    const Eigen::Vector3f colors[3] = {{0.9f, 0.2f, 0.2f}, {0.2f, 0.85f, 0.2f}, {0.25f, 0.4f, 1.0f}};
    for (int a = 0; a < 3; ++a) {
        segments.push_back({o, colors[a]});
        segments.push_back({o + length_m * X_WF.linear().col(a).cast<float>(), colors[a]});
    }
    drawLines(segments);
}

void Renderer::drawGrid(float height_m, float half_extent_m, float spacing_m, const Eigen::Vector2f& center_xy,
                        const Eigen::Vector3f& color) {
    std::vector<LineVertex> segments;
    const int n = static_cast<int>(std::round(half_extent_m / spacing_m));
    for (int i = -n; i <= n; ++i) {
        const float t = i * spacing_m;
        segments.push_back({{center_xy.x() + t, center_xy.y() - half_extent_m, height_m}, color});
        segments.push_back({{center_xy.x() + t, center_xy.y() + half_extent_m, height_m}, color});
        segments.push_back({{center_xy.x() - half_extent_m, center_xy.y() + t, height_m}, color});
        segments.push_back({{center_xy.x() + half_extent_m, center_xy.y() + t, height_m}, color});
    }
    drawLines(segments);
}

}  // namespace grasp::render
