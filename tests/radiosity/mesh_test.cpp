// The uniform mesh: element counts, welded vertices, area, locating hits, textured albedo,
// what mirrors, glass and index-matched boundaries become.
#include <gtest/gtest.h>

#include "core/error.h"
#include "radiosity/radiosity_mesh.h"
#include "radiosity_test_scenes.h"

namespace twopass {
namespace {

using namespace radiositytest;

SceneDescription unitQuad(const Material& material) {
  SceneDescription d;
  const uint32_t m = addMaterial(d, material);
  addQuad(d, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, m, "quad");
  return d;
}

TEST(RadiosityMesh, AQuadIsCutIntoNSquaredElementsPerTriangleWithItsDiagonalWelded) {
  const RenderScene scene(unitQuad(diffuse(Rgb(0.5f))));
  // Longest edge sqrt(2): n = ceil(1.4142 / 0.25) = 6, 36 elements per triangle.
  const RadiosityMesh mesh(scene, 0.25f);
  EXPECT_EQ(mesh.elements().size(), 72u);
  // A 7 x 7 grid of points: the diagonal's 7 points are shared by both triangles.
  EXPECT_EQ(mesh.vertexCount(), 49u);
  double area = 0;
  for (const RadiosityElement& e : mesh.elements()) area += e.area;
  EXPECT_NEAR(area, 1.0, 1e-6);
}

TEST(RadiosityMesh, LocateFindsTheElementHoldingThePointAndItsBarycentricWeights) {
  const RenderScene scene(unitQuad(diffuse(Rgb(0.5f))));
  const RadiosityMesh mesh(scene, 0.3f);
  const SceneDescription& d = scene.description();
  for (uint32_t t = 0; t < 2; ++t) {
    const uint32_t* idx = &d.geometry.indices[3 * t];
    for (float b1 : {0.0f, 0.13f, 0.5f, 0.77f, 1.0f})
      for (float b2 : {0.0f, 0.21f, 0.49f, 0.9f}) {
        if (b1 + b2 > 1.0f) continue;
        const Vec3 p = d.geometry.positions[idx[0]] * (1 - b1 - b2) + d.geometry.positions[idx[1]] * b1 +
                       d.geometry.positions[idx[2]] * b2;
        const MeshLocation at = mesh.locate(t, b1, b2);
        const RadiosityElement& e = mesh.elements()[at.element];
        EXPECT_EQ(e.triangle, t);
        Vec3 q{0.0f};
        for (int k = 0; k < 3; ++k) {
          EXPECT_GE(at.weights[k], -1e-6f);
          q += e.corner(mesh.positions(), k) * at.weights[k];
        }
        EXPECT_NEAR(length(q - p), 0.0f, 1e-5f) << "t " << t << " b1 " << b1 << " b2 " << b2;
      }
  }
}

TEST(RadiosityMesh, EmittersCarryPiTimesTheirRadianceOnTheFrontOnlyUnlessDoubleSided) {
  Material lamp = diffuse(Rgb(0.0f), Rgb(2.0f, 1.0f, 0.5f));
  const RenderScene single(unitQuad(lamp));
  const RadiosityMesh a(single, 1.0f);
  EXPECT_FLOAT_EQ(a.elements()[0].exitance[0].x, 2.0f * kPi);
  EXPECT_FLOAT_EQ(a.elements()[0].exitance[1].x, 0.0f);
  lamp.doubleSided = true;
  const RenderScene both(unitQuad(lamp));
  EXPECT_FLOAT_EQ(RadiosityMesh(both, 1.0f).elements()[0].exitance[1].z, 0.5f * kPi);
}

TEST(RadiosityMesh, MirrorsAndGlassAreDiffuseElementsOfTheirBaseColourAndIndexMatchedSkinsHaveNone) {
  Material mirror = diffuse(Rgb(0.9f));
  mirror.kind = MaterialKind::Mirror;
  Material skin = diffuse(Rgb(1.0f));
  skin.kind = MaterialKind::Dielectric;
  skin.ior = 1.0f;
  SceneDescription d = unitQuad(mirror);
  const uint32_t s = addMaterial(d, skin);
  addQuad(d, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}, s, "skin");
  const RenderScene scene(std::move(d));
  const RadiosityMesh mesh(scene, 2.0f);
  EXPECT_EQ(mesh.elements().size(), 2u);
  EXPECT_TRUE(mesh.meshed(0));
  EXPECT_FALSE(mesh.meshed(2));
  EXPECT_FLOAT_EQ(mesh.elements()[0].albedo.y, 0.9f);
}

TEST(RadiosityMesh, ATexturedElementTakesTheMeanColourOverItsArea) {
  SceneDescription d;
  Texture stripes;  // left half black, right half white (u < 0.5 | u >= 0.5), nearest
  stripes.width = 2;
  stripes.height = 1;
  stripes.rgb = {0, 0, 0, 1, 1, 1};
  stripes.nearest = true;
  stripes.wrapS = stripes.wrapT = TextureWrap::ClampToEdge;
  d.textures.push_back(stripes);
  Material m = diffuse(Rgb(0.8f));
  m.baseColorTexture = 0;
  const uint32_t id = addMaterial(d, m);
  addQuad(d, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, id, "quad");
  const RenderScene scene(std::move(d));
  // One element per triangle: half of the quad is white, so the two triangles average to 0.4.
  const RadiosityMesh mesh(scene, 2.0f);
  ASSERT_EQ(mesh.elements().size(), 2u);
  const float mean = (mesh.elements()[0].albedo.x + mesh.elements()[1].albedo.x) * 0.5f;
  EXPECT_NEAR(mean, 0.4f, 0.05f);
  EXPECT_GT(mesh.elements()[0].albedo.x, 0.0f);
}

TEST(RadiosityMesh, RefusesANonPositiveElementSizeAndAMeshTooLarge) {
  const RenderScene scene(unitQuad(diffuse(Rgb(0.5f))));
  EXPECT_THROW(RadiosityMesh(scene, 0.0f), InputError);
  EXPECT_THROW(RadiosityMesh(scene, -1.0f), InputError);
  EXPECT_THROW(RadiosityMesh(scene, 1e-4f, 1000), InputError);
}

}  // namespace
}  // namespace twopass
