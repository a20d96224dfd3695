// Triangle meshes: the value type the synthetic scenes build and the renderer draws, and loading of
// user meshes through assimp (OBJ, PLY, STL, glTF and the rest assimp reads).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace grasp::geometry {

struct TriangleMesh {
    std::vector<Eigen::Vector3f> vertices;  ///< metres, in the mesh's own frame M
    std::vector<Eigen::Vector3f> normals;   ///< unit, one per vertex (may be empty: flat shading)
    std::vector<Eigen::Vector3f> colors;    ///< linear RGB in [0, 1], one per vertex (may be empty)
    std::vector<Eigen::Vector2f> uvs;       ///< texture coordinates, u right and v down the image (may be empty)
    std::vector<std::array<std::uint32_t, 3>> triangles;

    bool empty() const { return triangles.empty(); }
    /// Axis-aligned bounds in M; {+inf, -inf} for an empty mesh.
    std::pair<Eigen::Vector3f, Eigen::Vector3f> bounds() const;
    double surfaceArea() const;
    /// Appends `other`, shifting its indices.
    void append(const TriangleMesh& other);
    /// Sets smooth per-vertex normals from the triangles (area weighted).
    void computeNormals();
};

/// A box centred on the origin with edge lengths `size` (metres); 24 vertices so each face is flat.
TriangleMesh makeBox(const Eigen::Vector3f& size);

/// Loads every mesh of a file into one, in the file's units, with the file's node transforms applied.
/// Vertex colours come from the file, or its materials' diffuse colours. Throws InputError naming the
/// file and assimp's reason when it cannot be read or holds no triangles.
TriangleMesh loadMesh(const std::filesystem::path& path);

/// Points on the mesh's surface, about `spacing_m` apart (area-weighted, deterministic for a seed).
std::vector<Eigen::Vector3d> sampleSurface(const TriangleMesh& mesh, double spacing_m, unsigned seed = 7);

/// Writes a binary little-endian PLY with normals and colours. Throws InputError when it cannot.
void writeMeshPly(const TriangleMesh& mesh, const std::filesystem::path& path);

}  // namespace grasp::geometry
