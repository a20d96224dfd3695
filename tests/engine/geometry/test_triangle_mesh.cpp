// Meshes: our box against its analytic area and bounds, and every format the studio promises
// (OBJ, PLY, STL, glTF) written by assimp's exporter and read back through loadMesh.
#include <fstream>

#include <gtest/gtest.h>

#include <assimp/Exporter.hpp>
#include <assimp/scene.h>

#include "core/errors.h"
#include "geometry/triangle_mesh.h"
#include "support/temp_dir.h"

using namespace grasp;
using namespace grasp::geometry;

namespace {

const Eigen::Vector3f kSize(0.2f, 0.12f, 0.08f);
double boxArea() { return 2.0 * (0.2 * 0.12 + 0.12 * 0.08 + 0.2 * 0.08); }

// A one-mesh assimp scene holding `mesh`, for the exporter.
void exportWithAssimp(const TriangleMesh& mesh, const std::string& format, const std::string& path) {
    aiScene scene;
    scene.mRootNode = new aiNode();
    scene.mMaterials = new aiMaterial* [1] { new aiMaterial() };
    scene.mNumMaterials = 1;
    scene.mMeshes = new aiMesh* [1] { new aiMesh() };
    scene.mNumMeshes = 1;
    scene.mRootNode->mMeshes = new unsigned[1]{0};
    scene.mRootNode->mNumMeshes = 1;
    aiMesh* m = scene.mMeshes[0];
    m->mMaterialIndex = 0;
    m->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
    m->mNumVertices = static_cast<unsigned>(mesh.vertices.size());
    m->mVertices = new aiVector3D[m->mNumVertices];
    m->mNormals = new aiVector3D[m->mNumVertices];
    for (unsigned i = 0; i < m->mNumVertices; ++i) {
        m->mVertices[i] = aiVector3D(mesh.vertices[i].x(), mesh.vertices[i].y(), mesh.vertices[i].z());
        m->mNormals[i] = aiVector3D(mesh.normals[i].x(), mesh.normals[i].y(), mesh.normals[i].z());
    }
    m->mNumFaces = static_cast<unsigned>(mesh.triangles.size());
    m->mFaces = new aiFace[m->mNumFaces];
    for (unsigned f = 0; f < m->mNumFaces; ++f) {
        m->mFaces[f].mNumIndices = 3;
        m->mFaces[f].mIndices = new unsigned[3]{mesh.triangles[f][0], mesh.triangles[f][1], mesh.triangles[f][2]};
    }
    Assimp::Exporter exporter;
    ASSERT_EQ(exporter.Export(&scene, format, path), AI_SUCCESS) << format << ": " << exporter.GetErrorString();
}

}  // namespace

TEST(TriangleMesh, BoxHasAnalyticAreaBoundsAndOutwardNormals) {
    const TriangleMesh box = makeBox(kSize);
    EXPECT_EQ(box.triangles.size(), 12u);
    EXPECT_NEAR(box.surfaceArea(), boxArea(), 1e-7);
    const auto [lo, hi] = box.bounds();
    EXPECT_TRUE(lo.isApprox(-0.5f * kSize));
    EXPECT_TRUE(hi.isApprox(0.5f * kSize));
    // Winding: every triangle's geometric normal points away from the centre.
    for (const auto& t : box.triangles) {
        const Eigen::Vector3f a = box.vertices[t[0]], b = box.vertices[t[1]], c = box.vertices[t[2]];
        const Eigen::Vector3f n = (b - a).cross(c - a);
        EXPECT_GT(n.dot((a + b + c) / 3.0f), 0.0f);
    }
}

class MeshFormat : public ::testing::TestWithParam<std::pair<std::string, std::string>> {};

TEST_P(MeshFormat, LoadsThroughAssimp) {
    const auto& [format, extension] = GetParam();
    test::TempDir tmp;
    const std::string path = (tmp / ("box." + extension)).string();
    exportWithAssimp(makeBox(kSize), format, path);
    const TriangleMesh loaded = loadMesh(path);
    EXPECT_EQ(loaded.triangles.size(), 12u);
    EXPECT_NEAR(loaded.surfaceArea(), boxArea(), 1e-5);
    const auto [lo, hi] = loaded.bounds();
    EXPECT_LT((lo + 0.5f * kSize).cwiseAbs().maxCoeff(), 1e-5f);
    EXPECT_LT((hi - 0.5f * kSize).cwiseAbs().maxCoeff(), 1e-5f);
    EXPECT_EQ(loaded.normals.size(), loaded.vertices.size());
}

INSTANTIATE_TEST_SUITE_P(Formats, MeshFormat,
                         ::testing::Values(std::make_pair("obj", "obj"), std::make_pair("ply", "ply"),
                                           std::make_pair("stl", "stl"), std::make_pair("gltf2", "gltf"),
                                           std::make_pair("glb2", "glb")),
                         [](const auto& info) { return info.param.first; });

TEST(TriangleMesh, OurPlyWriterRoundTripsWithColours) {
    test::TempDir tmp;
    TriangleMesh box = makeBox(kSize);
    box.colors.assign(box.vertices.size(), Eigen::Vector3f(1.0f, 0.5f, 0.0f));
    writeMeshPly(box, tmp / "box.ply");
    const TriangleMesh loaded = loadMesh(tmp / "box.ply");
    EXPECT_NEAR(loaded.surfaceArea(), boxArea(), 1e-6);
    ASSERT_EQ(loaded.colors.size(), loaded.vertices.size());
    EXPECT_NEAR(loaded.colors[0].x(), 1.0f, 1e-3);
    EXPECT_NEAR(loaded.colors[0].y(), 128.0f / 255.0f, 1e-3);
}

TEST(TriangleMesh, BadFilesNameThemselves) {
    test::TempDir tmp;
    try {
        loadMesh(tmp / "missing.obj");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("missing.obj: mesh file is missing"), std::string::npos) << e.what();
    }
    std::ofstream(tmp / "garbage.stl") << "solid x\n facet normal nonsense\n";
    try {
        loadMesh(tmp / "garbage.stl");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("garbage.stl"), std::string::npos) << e.what();
    }
}
