#include "geometry/triangle_mesh.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <random>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include "core/errors.h"

namespace grasp::geometry {

std::pair<Eigen::Vector3f, Eigen::Vector3f> TriangleMesh::bounds() const {
    const float inf = std::numeric_limits<float>::infinity();
    Eigen::Vector3f lo = Eigen::Vector3f::Constant(inf), hi = Eigen::Vector3f::Constant(-inf);
    for (const auto& v : vertices) {
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
    }
    return {lo, hi};
}

double TriangleMesh::surfaceArea() const {
    double area = 0.0;
    for (const auto& t : triangles) {
        const Eigen::Vector3d a = vertices[t[0]].cast<double>(), b = vertices[t[1]].cast<double>(),
                              c = vertices[t[2]].cast<double>();
        area += 0.5 * (b - a).cross(c - a).norm();
    }
    return area;
}

void TriangleMesh::append(const TriangleMesh& other) {
    const auto offset = static_cast<std::uint32_t>(vertices.size());
    const bool had_normals = normals.size() == vertices.size() && !vertices.empty();
    const bool had_colors = colors.size() == vertices.size() && !vertices.empty();
    const bool had_uvs = uvs.size() == vertices.size() && !vertices.empty();
    const bool first = vertices.empty();
    vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
    // Keep per-vertex attributes aligned: pad with defaults where one side lacks them.
    if (first || had_normals || !other.normals.empty()) {
        normals.resize(offset, Eigen::Vector3f::UnitZ());
        if (other.normals.size() == other.vertices.size())
            normals.insert(normals.end(), other.normals.begin(), other.normals.end());
        else normals.resize(vertices.size(), Eigen::Vector3f::UnitZ());
    }
    if (first || had_colors || !other.colors.empty()) {
        colors.resize(offset, Eigen::Vector3f::Ones());
        if (other.colors.size() == other.vertices.size())
            colors.insert(colors.end(), other.colors.begin(), other.colors.end());
        else colors.resize(vertices.size(), Eigen::Vector3f::Ones());
    }
    if (had_uvs || !other.uvs.empty()) {
        uvs.resize(offset, Eigen::Vector2f::Zero());
        if (other.uvs.size() == other.vertices.size()) uvs.insert(uvs.end(), other.uvs.begin(), other.uvs.end());
        else uvs.resize(vertices.size(), Eigen::Vector2f::Zero());
    }
    for (const auto& t : other.triangles) triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
}

void TriangleMesh::computeNormals() {
    normals.assign(vertices.size(), Eigen::Vector3f::Zero());
    for (const auto& t : triangles) {
        const Eigen::Vector3f n = (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]);
        for (auto i : t) normals[i] += n;  // |n| = twice the area: area weighting for free
    }
    for (auto& n : normals) {
        const float len = n.norm();
        n = len > 0 ? Eigen::Vector3f(n / len) : Eigen::Vector3f::UnitZ();
    }
}

TriangleMesh makeBox(const Eigen::Vector3f& size) {
    TriangleMesh m;
    const Eigen::Vector3f h = 0.5f * size;
    for (int axis = 0; axis < 3; ++axis) {
        for (int sign : {-1, 1}) {
            const int a = (axis + 1) % 3, b = (axis + 2) % 3;
            Eigen::Vector3f n = Eigen::Vector3f::Zero();
            n[axis] = static_cast<float>(sign);
            const auto base = static_cast<std::uint32_t>(m.vertices.size());
            for (int corner = 0; corner < 4; ++corner) {
                Eigen::Vector3f p;
                p[axis] = sign * h[axis];
                p[a] = ((corner == 1 || corner == 2) ? 1 : -1) * h[a];
                p[b] = (corner >= 2 ? 1 : -1) * h[b];
                m.vertices.push_back(p);
                m.normals.push_back(n);
            }
            // Counter-clockwise seen from outside: (a, b, n) is right-handed, so flip for sign < 0.
            if (sign > 0) {
                m.triangles.push_back({base, base + 1, base + 2});
                m.triangles.push_back({base, base + 2, base + 3});
            } else {
                m.triangles.push_back({base, base + 2, base + 1});
                m.triangles.push_back({base, base + 3, base + 2});
            }
        }
    }
    return m;
}

TriangleMesh loadMesh(const std::filesystem::path& path) {
    if (!std::filesystem::exists(path)) throw InputError(path.string() + ": mesh file is missing");
    Assimp::Importer importer;
    const aiScene* scene = importer.ReadFile(path.string(), aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                                                aiProcess_GenSmoothNormals |
                                                                aiProcess_PreTransformVertices | aiProcess_SortByPType);
    if (!scene || !scene->mRootNode) {
        throw InputError(path.string() + ": cannot read mesh (" + importer.GetErrorString() + ")");
    }
    TriangleMesh out;
    for (unsigned mi = 0; mi < scene->mNumMeshes; ++mi) {
        const aiMesh* mesh = scene->mMeshes[mi];
        if (!(mesh->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
        Eigen::Vector3f material_color = Eigen::Vector3f::Constant(0.8f);
        if (scene->mMaterials && mesh->mMaterialIndex < scene->mNumMaterials) {
            aiColor4D c;
            if (scene->mMaterials[mesh->mMaterialIndex]->Get(AI_MATKEY_COLOR_DIFFUSE, c) == AI_SUCCESS)
                material_color = {c.r, c.g, c.b};
        }
        TriangleMesh part;
        for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
            part.vertices.emplace_back(mesh->mVertices[v].x, mesh->mVertices[v].y, mesh->mVertices[v].z);
            if (mesh->HasNormals())
                part.normals.emplace_back(mesh->mNormals[v].x, mesh->mNormals[v].y, mesh->mNormals[v].z);
            if (mesh->HasVertexColors(0))
                part.colors.emplace_back(mesh->mColors[0][v].r, mesh->mColors[0][v].g, mesh->mColors[0][v].b);
            else part.colors.push_back(material_color);
        }
        for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
            const aiFace& face = mesh->mFaces[f];
            if (face.mNumIndices == 3) part.triangles.push_back({face.mIndices[0], face.mIndices[1], face.mIndices[2]});
        }
        out.append(part);
    }
    if (out.empty()) throw InputError(path.string() + ": the file holds no triangles");
    if (out.normals.size() != out.vertices.size()) out.computeNormals();
    return out;
}

void writeMeshPly(const TriangleMesh& mesh, const std::filesystem::path& path) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path.string() + ": cannot write mesh");
    const bool has_normals = mesh.normals.size() == mesh.vertices.size();
    const bool has_colors = mesh.colors.size() == mesh.vertices.size();
    out << "ply\nformat binary_little_endian 1.0\ncomment written by Grasp Studio\n"
        << "element vertex " << mesh.vertices.size() << "\nproperty float x\nproperty float y\nproperty float z\n";
    if (has_normals) out << "property float nx\nproperty float ny\nproperty float nz\n";
    if (has_colors) out << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    out << "element face " << mesh.triangles.size() << "\nproperty list uchar uint vertex_indices\nend_header\n";
    for (size_t i = 0; i < mesh.vertices.size(); ++i) {
        out.write(reinterpret_cast<const char*>(mesh.vertices[i].data()), 12);
        if (has_normals) out.write(reinterpret_cast<const char*>(mesh.normals[i].data()), 12);
        if (has_colors) {
            for (int c = 0; c < 3; ++c) {
                const auto byte = static_cast<unsigned char>(
                    std::lround(std::clamp(mesh.colors[i][c], 0.f, 1.f) * 255.f));
                out.put(static_cast<char>(byte));
            }
        }
    }
    for (const auto& t : mesh.triangles) {
        out.put(3);
        out.write(reinterpret_cast<const char*>(t.data()), 12);
    }
    if (!out) throw InputError(path.string() + ": write failed");
}

std::vector<Eigen::Vector3d> sampleSurface(const TriangleMesh& mesh, double spacing_m, unsigned seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    std::vector<Eigen::Vector3d> out;
    for (const auto& t : mesh.triangles) {
        const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>(), b = mesh.vertices[t[1]].cast<double>(),
                              c = mesh.vertices[t[2]].cast<double>();
        // Expected count area / spacing^2; the fraction drawn, so small triangles still count.
        const double n_exact = 0.5 * (b - a).cross(c - a).norm() / (spacing_m * spacing_m);
        int n = static_cast<int>(n_exact);
        if (u01(rng) < n_exact - n) ++n;
        for (int i = 0; i < n; ++i) {
            double r1 = u01(rng), r2 = u01(rng);
            if (r1 + r2 > 1.0) r1 = 1.0 - r1, r2 = 1.0 - r2;
            out.push_back(a + r1 * (b - a) + r2 * (c - a));
        }
    }
    return out;
}

}  // namespace grasp::geometry
