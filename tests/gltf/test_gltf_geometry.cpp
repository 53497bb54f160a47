// Geometry: the three file packings, index types, strides, strips and fans, the node
// hierarchy (a mirrored transform: positions, normals, winding) and degenerate triangles.
#include <cmath>

#include "tests/gltf/gltf_test_util.h"

namespace twopass::gltf_test {
namespace {

Vec3 triangleNormal(const SceneDescription& s, size_t t) {
  const auto& g = s.geometry;
  const Vec3 p0 = g.positions[g.indices[3 * t]], p1 = g.positions[g.indices[3 * t + 1]],
             p2 = g.positions[g.indices[3 * t + 2]];
  return cross(p1 - p0, p2 - p0);
}

void expectNear(Vec3 a, Vec3 b, float eps = 1e-5f) {
  EXPECT_NEAR(a.x, b.x, eps);
  EXPECT_NEAR(a.y, b.y, eps);
  EXPECT_NEAR(a.z, b.z, eps);
}

class GltfPacking : public ::testing::TestWithParam<Packing> {};

TEST_P(GltfPacking, OneTriangleLoadsIdentically) {
  GltfBuilder b;
  b.addNode({{"mesh", b.addTriangleMesh()}, {"name", "tri"}});
  const auto file = b.write(testFolder(), "scene", GetParam());
  const SceneDescription s = loadGltfScene(file);
  ASSERT_EQ(s.geometry.triangleCount(), 1u);
  ASSERT_EQ(s.geometry.positions.size(), 3u);
  expectNear(s.geometry.positions[1], {1, 0, 0});
  expectNear(s.geometry.positions[2], {0, 1, 0});
  ASSERT_EQ(s.geometry.normals.size(), 3u);
  expectNear(s.geometry.normals[0], {0, 0, 1});
  ASSERT_EQ(s.geometry.uvs.size(), 3u);
  EXPECT_FLOAT_EQ(s.geometry.uvs[1].x, 1.0f);
  EXPECT_GT(triangleNormal(s, 0).z, 0.0f);
  ASSERT_EQ(s.objects.size(), 1u);
  EXPECT_EQ(s.objects[0].name, "tri");
  EXPECT_EQ(s.objects[0].jsonPath, "/nodes/0 -> /meshes/0/primitives/0");
  EXPECT_EQ(s.objects[0].triangleCount, 1u);
  // No material: the glTF default, white Lambertian.
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_EQ(s.materials[0].kind, MaterialKind::Diffuse);
  expectNear(s.materials[0].baseColor, {1, 1, 1});
  EXPECT_EQ(s.geometry.materialIds[0], 0u);
  EXPECT_EQ(s.sourceFile, file);
}

INSTANTIATE_TEST_SUITE_P(AllPackings, GltfPacking, ::testing::Values(Packing::Glb, Packing::Embedded, Packing::External));

TEST(GltfGeometry, IndexTypesU8U16U32AgreeAndNonIndexedToo) {
  const std::vector<float> quad = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  std::vector<std::vector<Vec3>> results;
  for (int type = 0; type < 4; ++type) {
    GltfBuilder b;
    int mesh;
    if (type == 3) {  // non-indexed: the 6 corners spelled out
      mesh = b.addMesh({{"POSITION", b.addVec3({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 0, 0, 1, 1, 0, 0, 1, 0})}});
    } else {
      const int pos = b.addVec3(quad);
      const int idx = type == 0 ? b.addIndices<uint8_t>({0, 1, 2, 0, 2, 3})
                      : type == 1 ? b.addIndices<uint16_t>({0, 1, 2, 0, 2, 3})
                                  : b.addIndices<uint32_t>({0, 1, 2, 0, 2, 3});
      mesh = b.addMesh({{"POSITION", pos}}, idx);
    }
    b.addNode({{"mesh", mesh}});
    const SceneDescription s = loadGltfScene(b.write(testFolder(), std::string("s").append(std::to_string(type)), Packing::Glb));
    ASSERT_EQ(s.geometry.triangleCount(), 2u);
    EXPECT_TRUE(s.geometry.normals.empty());  // no mesh supplied normals
    EXPECT_TRUE(s.geometry.uvs.empty());
    std::vector<Vec3> corners;
    for (uint32_t i : s.geometry.indices) corners.push_back(s.geometry.positions[i]);
    results.push_back(corners);
  }
  for (size_t r = 1; r < results.size(); ++r)
    for (size_t i = 0; i < 6; ++i) expectNear(results[r][i], results[0][i]);
}

TEST(GltfGeometry, StripsAndFansBecomeCcwTriangles) {
  for (int mode : {5, 6}) {
    GltfBuilder b;
    // Strip order zig-zags; fan order goes round the first vertex. Both cover the unit square.
    const std::vector<float> strip = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
    const std::vector<float> fan = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    b.addNode({{"mesh", b.addMesh({{"POSITION", b.addVec3(mode == 5 ? strip : fan)}}, -1, -1, mode)}});
    const SceneDescription s = loadGltfScene(b.write(testFolder(), std::string("m").append(std::to_string(mode)), Packing::Glb));
    ASSERT_EQ(s.geometry.triangleCount(), 2u) << mode;
    float area = 0;
    for (size_t t = 0; t < 2; ++t) {
      const Vec3 n = triangleNormal(s, t);
      EXPECT_GT(n.z, 0.0f) << "mode " << mode << " triangle " << t << " is not CCW";
      area += 0.5f * length(n);
    }
    EXPECT_NEAR(area, 1.0f, 1e-6f);
  }
}

TEST(GltfGeometry, ByteStrideInterleavedAndNormalizedTexcoords) {
  GltfBuilder b;
  // Interleaved position + normal, 24-byte stride.
  const std::vector<float> interleaved = {0, 0, 0, 0, 0, 1, 2, 0, 0, 0, 0, 1, 0, 2, 0, 0, 0, 1};
  const int view = b.addView(interleaved.data(), interleaved.size() * 4, 24);
  const int pos = b.addAccessor(view, 5126, 3, "VEC3");
  const int nrm = b.addAccessor(view, 5126, 3, "VEC3", false, 12);
  const std::vector<uint8_t> uv8 = {0, 255, 255, 128, 51, 0, 0, 0};  // padded to 4-byte elements
  const int uvView = b.addView(uv8.data(), uv8.size(), 4);
  const int uv = b.addAccessor(uvView, 5121, 2, "VEC2", true);  // only 2 used: count check below
  (void)uv;
  const std::vector<uint16_t> uv16 = {0, 65535, 65535, 32768, 13107, 0};
  const int uvs = b.addAccessor(b.addView(uv16.data(), uv16.size() * 2), 5123, 3, "VEC2", true);
  b.addNode({{"mesh", b.addMesh({{"POSITION", pos}, {"NORMAL", nrm}, {"TEXCOORD_0", uvs}})}});
  const SceneDescription s = loadGltfScene(b.write(testFolder(), "s", Packing::Glb));
  ASSERT_EQ(s.geometry.triangleCount(), 1u);
  expectNear(s.geometry.positions[1], {2, 0, 0});
  expectNear(s.geometry.positions[2], {0, 2, 0});
  expectNear(s.geometry.normals[2], {0, 0, 1});
  EXPECT_FLOAT_EQ(s.geometry.uvs[0].y, 1.0f);
  EXPECT_FLOAT_EQ(s.geometry.uvs[1].y, 32768.0f / 65535.0f);
  EXPECT_FLOAT_EQ(s.geometry.uvs[2].x, 13107.0f / 65535.0f);

  GltfBuilder b8;  // unsigned byte texture coordinates
  const int pos8 = b8.addVec3({0, 0, 0, 1, 0, 0, 0, 1, 0});
  const std::vector<uint8_t> uvBytes = {0, 255, 0, 0, 255, 128, 0, 0, 51, 0, 0, 0};
  const int uvAcc = b8.addAccessor(b8.addView(uvBytes.data(), uvBytes.size(), 4), 5121, 3, "VEC2", true);
  b8.addNode({{"mesh", b8.addMesh({{"POSITION", pos8}, {"TEXCOORD_0", uvAcc}})}});
  const SceneDescription s8 = loadGltfScene(b8.write(testFolder(), "s8", Packing::Glb));
  EXPECT_FLOAT_EQ(s8.geometry.uvs[0].y, 1.0f);
  EXPECT_FLOAT_EQ(s8.geometry.uvs[1].x, 1.0f);
  EXPECT_FLOAT_EQ(s8.geometry.uvs[1].y, 128.0f / 255.0f);
  EXPECT_FLOAT_EQ(s8.geometry.uvs[2].x, 0.2f);
}

// Parent: translate (1,2,3), rotate +90 deg about Y. Child: scale (-1,1,1) (a mirror).
// Local triangle (0,0,0),(1,0,0),(0,1,0) with normal +z maps to (1,2,3),(1,2,4),(1,3,3);
// the normal (inverse transpose) becomes +x, and the winding must flip to stay CCW about +x.
TEST(GltfGeometry, HierarchyWithNegativeScale) {
  GltfBuilder b;
  const int mesh = b.addTriangleMesh();
  const double h = std::sqrt(0.5);
  const int child = b.addNode({{"mesh", mesh}, {"scale", {-1, 1, 1}}, {"name", "mirrored"}}, false);
  b.addNode({{"translation", {1, 2, 3}}, {"rotation", {0, h, 0, h}}, {"children", {child}}});
  // A third node with an explicit column-major matrix: translation (0,0,5) and scale 2.
  b.addNode({{"mesh", mesh}, {"matrix", {2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 0, 0, 5, 1}}});
  const SceneDescription s = loadGltfScene(b.write(testFolder(), "h", Packing::Glb));
  ASSERT_EQ(s.geometry.triangleCount(), 2u);
  ASSERT_EQ(s.objects.size(), 2u);
  EXPECT_EQ(s.objects[0].jsonPath, "/nodes/0 -> /meshes/0/primitives/0");
  EXPECT_EQ(s.objects[0].name, "mirrored");
  const auto& g = s.geometry;
  expectNear(g.positions[0], {1, 2, 3});
  expectNear(g.positions[1], {1, 2, 4});
  expectNear(g.positions[2], {1, 3, 3});
  for (int i = 0; i < 3; ++i) expectNear(g.normals[size_t(i)], {1, 0, 0});
  const Vec3 n = triangleNormal(s, 0);
  EXPECT_GT(dot(normalize(n), Vec3(1, 0, 0)), 0.999f) << "winding not flipped for the mirrored node";
  // The matrix node: positions scaled by 2 and moved to z = 5, normal unchanged, CCW kept.
  expectNear(g.positions[4], {2, 0, 5});
  expectNear(g.positions[5], {0, 2, 5});
  expectNear(g.normals[3], {0, 0, 1});
  EXPECT_GT(triangleNormal(s, 1).z, 0.0f);
}

TEST(GltfGeometry, NonUniformScaleUsesInverseTransposeForNormals) {
  GltfBuilder b;
  // A slanted triangle with normal (1,0,1)/sqrt2 in the plane x + z = 1; scale x by 2.
  const int pos = b.addVec3({1, 0, 0, 1, 1, 0, 0, 0, 1});
  const float r = float(std::sqrt(0.5));
  const int nrm = b.addVec3({r, 0, r, r, 0, r, r, 0, r});
  b.addNode({{"mesh", b.addMesh({{"POSITION", pos}, {"NORMAL", nrm}})}, {"scale", {2, 1, 1}}});
  const SceneDescription s = loadGltfScene(b.write(testFolder(), "s", Packing::Glb));
  // The plane becomes x/2 + z = 1: normal (1/2, 0, 1) normalized.
  expectNear(s.geometry.normals[0], normalize(Vec3(0.5f, 0, 1)));
  EXPECT_GT(dot(normalize(triangleNormal(s, 0)), s.geometry.normals[0]), 0.999f);
}

TEST(GltfGeometry, DegenerateTrianglesSkippedAndCounted) {
  GltfBuilder b;
  // Triangle 0 fine, 1 repeats an index, 2 is collinear.
  const int pos = b.addVec3({0, 0, 0, 1, 0, 0, 0, 1, 0, 2, 0, 0});
  b.addNode({{"mesh", b.addMesh({{"POSITION", pos}}, b.addIndices<uint16_t>({0, 1, 2, 0, 1, 1, 0, 1, 3}))}});
  const SceneDescription s = loadGltfScene(b.write(testFolder(), "d", Packing::Glb));
  EXPECT_EQ(s.geometry.triangleCount(), 1u);
  EXPECT_EQ(s.degenerateTrianglesSkipped, 2u);
  EXPECT_EQ(s.objects[0].triangleCount, 1u);
  EXPECT_TRUE(hasWarningContaining(s, "degenerate (zero-area) triangles skipped (2)"));
  EXPECT_TRUE(hasWarningContaining(s, "/nodes/0 -> /meshes/0/primitives/0 (2)"));
}

TEST(GltfGeometry, PrimitiveWithoutNormalsGetsFlatNormalsWhenOthersHaveThem) {
  GltfBuilder b;
  b.addNode({{"mesh", b.addTriangleMesh()}});
  // A quad in the plane x = 0 facing +x, no normals: flat normals, one vertex per corner.
  const int pos = b.addVec3({0, 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1});
  b.addNode({{"mesh", b.addMesh({{"POSITION", pos}}, b.addIndices<uint8_t>({0, 1, 2, 0, 2, 3}))}});
  const SceneDescription s = loadGltfScene(b.write(testFolder(), "f", Packing::Glb));
  ASSERT_EQ(s.geometry.triangleCount(), 3u);
  ASSERT_EQ(s.geometry.normals.size(), s.geometry.positions.size());
  ASSERT_EQ(s.geometry.uvs.size(), s.geometry.positions.size());
  EXPECT_EQ(s.geometry.positions.size(), 3u + 6u);
  for (size_t i = 3; i < 9; ++i) expectNear(s.geometry.normals[i], {1, 0, 0});
}

TEST(GltfGeometry, PointsAndLinesSkippedWithWarning) {
  GltfBuilder b;
  b.addNode({{"mesh", b.addTriangleMesh()}});
  b.addNode({{"mesh", b.addMesh({{"POSITION", b.addVec3({0, 0, 0, 1, 1, 1})}}, -1, -1, 1)}});
  const SceneDescription s = loadGltfScene(b.write(testFolder(), "l", Packing::Glb));
  EXPECT_EQ(s.geometry.triangleCount(), 1u);
  EXPECT_TRUE(hasWarningContaining(s, "points and lines primitives (skipped): /meshes/1/primitives/0 (LINES)"));
}

TEST(GltfGeometry, DefaultSceneSelectionAndRootNodesWithoutScenes) {
  GltfBuilder b;
  const int mesh = b.addTriangleMesh();
  b.addNode({{"mesh", mesh}});                                  // scene 0
  b.addNode({{"mesh", mesh}, {"translation", {0, 0, 7}}}, false);  // scene 1 only
  b.doc["scenes"].push_back({{"nodes", {1}}});
  b.doc["scene"] = 1;
  SceneDescription s = loadGltfScene(b.write(testFolder(), "a", Packing::Glb));
  ASSERT_EQ(s.geometry.triangleCount(), 1u);
  EXPECT_FLOAT_EQ(s.geometry.positions[0].z, 7.0f);
  b.doc.erase("scene");
  b.doc.erase("scenes");  // every root node
  s = loadGltfScene(b.write(testFolder(), "b", Packing::Glb));
  EXPECT_EQ(s.geometry.triangleCount(), 2u);
}

}  // namespace
}  // namespace twopass::gltf_test

namespace twopass::gltf_test {
namespace {

// A hand-written file (tests/gltf/data): one triangle, a camera and a 68.3 cd point light.
TEST(GltfGeometry, HandWrittenEmbeddedFile) {
  const auto file = std::filesystem::path(TWOPASS_SOURCE_DIR) / "tests/gltf/data/triangle_embedded.gltf";
  const SceneDescription s = loadGltfScene(file);
  ASSERT_EQ(s.geometry.triangleCount(), 1u);
  EXPECT_FLOAT_EQ(s.geometry.positions[1].x, 2.0f);
  EXPECT_FLOAT_EQ(s.geometry.positions[2].y, 2.0f);
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_FLOAT_EQ(s.materials[0].baseColor.x, 0.5f);
  ASSERT_EQ(s.cameras.size(), 1u);
  EXPECT_EQ(selectCamera(s, "cam").position.z, 3.0f);
  ASSERT_EQ(s.lights.size(), 1u);
  EXPECT_NEAR(s.lights[0].intensity.x, 0.1f, 1e-7f);  // 68.3 cd / 683
  EXPECT_TRUE(s.warnings.empty());
}

}  // namespace
}  // namespace twopass::gltf_test
