// Materials (each kind, emission, defaults), base-colour textures (sRGB decoding, sampler
// state), punctual lights (unit conversion), cameras (node transforms, auto camera,
// selectCamera) and the warnings for unsupported features.
#include <cmath>

#include <OpenImageIO/imageio.h>

#include "tests/gltf/gltf_test_util.h"

namespace twopass::gltf_test {
namespace {

// The sRGB decoding written out independently of the loader.
float srgb(int v8) {
  const double c = v8 / 255.0;
  return float(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
}

SceneDescription loadWithMaterials(const std::vector<json>& materials, const std::string& stem = "m") {
  GltfBuilder b;
  for (size_t i = 0; i < materials.size(); ++i) b.addNode({{"mesh", b.addTriangleMesh(b.addMaterial(materials[i]))}});
  return loadGltfScene(b.write(testFolder(), stem, Packing::Glb));
}

TEST(GltfMaterials, EachKind) {
  const SceneDescription s = loadWithMaterials({
      {{"name", "diffuse"}, {"pbrMetallicRoughness", {{"baseColorFactor", {0.5, 0.25, 0.125, 1}}, {"metallicFactor", 0}}}},
      {{"name", "mirror"}, {"pbrMetallicRoughness", {{"baseColorFactor", {0.9, 0.8, 0.7, 1}}, {"roughnessFactor", 0.05}}}},
      {{"name", "roughmetal"}, {"pbrMetallicRoughness", {{"baseColorFactor", {0.6, 0.6, 0.6, 1}}}}},  // defaults 1, 1
      {{"name", "glass"},
       {"pbrMetallicRoughness", {{"metallicFactor", 0}, {"roughnessFactor", 0}}},
       {"extensions", {{"KHR_materials_transmission", {{"transmissionFactor", 1}}}, {"KHR_materials_ior", {{"ior", 1.33}}}}}},
      {{"name", "glass-default-ior"},
       {"pbrMetallicRoughness", {{"metallicFactor", 0}, {"roughnessFactor", 0}}},
       {"extensions", {{"KHR_materials_transmission", {{"transmissionFactor", 0.5}}}}}},
      {{"name", "haze"},
       {"pbrMetallicRoughness", {{"metallicFactor", 0}}},
       {"extensions", {{"KHR_materials_transmission", {{"transmissionFactor", 0.3}}}}}},
      {{"name", "lamp"},
       {"doubleSided", true},
       {"emissiveFactor", {0.9, 0.95, 1.0}},
       {"pbrMetallicRoughness", {{"metallicFactor", 0}, {"baseColorFactor", {0, 0, 0, 1}}}},
       {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 15}}}}}},
      {{"name", "blender-diffuse"},
       {"pbrMetallicRoughness", {{"metallicFactor", 0}}},
       {"extensions", {{"KHR_materials_specular", {{"specularColorFactor", {0, 0, 0}}}}, {"KHR_materials_ior", {{"ior", 1.45}}}}}},
  });
  ASSERT_EQ(s.materials.size(), 8u);
  const auto& m = s.materials;
  EXPECT_EQ(m[0].kind, MaterialKind::Diffuse);
  EXPECT_FLOAT_EQ(m[0].baseColor.y, 0.25f);
  EXPECT_FALSE(m[0].isEmissive());
  EXPECT_EQ(m[1].kind, MaterialKind::Mirror);
  EXPECT_FLOAT_EQ(m[1].baseColor.x, 0.9f);
  EXPECT_EQ(m[2].kind, MaterialKind::Diffuse);  // rough metal -> Lambertian with its base colour
  EXPECT_FLOAT_EQ(m[2].baseColor.x, 0.6f);
  EXPECT_EQ(m[3].kind, MaterialKind::Dielectric);
  EXPECT_FLOAT_EQ(m[3].ior, 1.33f);
  EXPECT_EQ(m[4].kind, MaterialKind::Dielectric);
  EXPECT_FLOAT_EQ(m[4].ior, 1.5f);
  EXPECT_EQ(m[5].kind, MaterialKind::Diffuse);
  EXPECT_EQ(m[6].kind, MaterialKind::Diffuse);
  EXPECT_TRUE(m[6].doubleSided);
  EXPECT_NEAR(m[6].emission.x, 13.5f, 1e-5f);
  EXPECT_NEAR(m[6].emission.y, 14.25f, 1e-5f);
  EXPECT_NEAR(m[6].emission.z, 15.0f, 1e-5f);
  EXPECT_FALSE(m[0].doubleSided);
  EXPECT_EQ(m[7].kind, MaterialKind::Diffuse);
  EXPECT_FLOAT_EQ(m[7].baseColor.x, 1.0f);
  for (uint32_t t = 0; t < 8; ++t) EXPECT_EQ(s.geometry.materialIds[t], t);

  EXPECT_TRUE(hasWarningContaining(s, "rough metals"));
  EXPECT_TRUE(hasWarningContaining(s, "/materials/2 (roughmetal)"));
  EXPECT_TRUE(hasWarningContaining(s, "partial transmission (transmissionFactor < 0.5) rendered as Lambertian: /materials/5 (haze)"));
  EXPECT_FALSE(hasWarningContaining(s, "KHR_materials_specular"));  // black specular colour is consistent
  EXPECT_FALSE(hasWarningContaining(s, "KHR_materials_ior"));
  for (const auto& w : s.warnings) EXPECT_EQ(w.find("/materials/1"), std::string::npos) << w;  // the mirror
}

TEST(GltfMaterials, SpecularColourWarnsAndBadFactorsAreErrors) {
  SceneDescription s = loadWithMaterials(
      {{{"pbrMetallicRoughness", {{"metallicFactor", 0}}},
        {"extensions", {{"KHR_materials_specular", {{"specularColorFactor", {1, 1, 1}}}}}}}});
  EXPECT_TRUE(hasWarningContaining(s, "/materials/0/extensions/KHR_materials_specular"));
  const std::string msg = inputErrorOf(
      [&] { loadWithMaterials({{{"pbrMetallicRoughness", {{"baseColorFactor", {2, 0, 0, 1}}}}}}, "bad"); });
  EXPECT_NE(msg.find("bad.glb"), std::string::npos) << msg;
  EXPECT_NE(msg.find("/materials/0/pbrMetallicRoughness/baseColorFactor"), std::string::npos) << msg;
}

TEST(GltfMaterials, UnsupportedFeaturesWarnedOnceWithTheirPaths) {
  GltfBuilder b;
  const int mat = b.addMaterial({{"pbrMetallicRoughness", {{"metallicFactor", 0}}},
                                 {"normalTexture", {{"index", 0}}},
                                 {"occlusionTexture", {{"index", 0}}},
                                 {"emissiveTexture", {{"index", 0}}},
                                 {"alphaMode", "BLEND"},
                                 {"extensions", {{"KHR_materials_sheen", json::object()}}}});
  b.addMaterial({{"extensions", {{"KHR_materials_sheen", json::object()}}}});
  b.addMaterial({{"pbrMetallicRoughness", {{"metallicRoughnessTexture", {{"index", 0}}}, {"metallicFactor", 0}}}});
  json transformed = {{"index", 0}, {"texCoord", 1}};
  transformed["extensions"]["KHR_texture_transform"]["scale"] = {2, 2};
  json pbr = {{"metallicFactor", 0}};
  pbr["baseColorTexture"] = transformed;
  b.addMaterial({{"pbrMetallicRoughness", pbr}});
  const int mesh = b.addTriangleMesh(mat);
  b.doc["meshes"][0]["primitives"][0]["targets"] = json::array({json{{"POSITION", 0}}});
  b.doc["accessors"][0]["sparse"] = {{"count", 1},
                                     {"indices", {{"bufferView", 3}, {"componentType", 5123}}},
                                     {"values", {{"bufferView", 0}}}};
  b.doc["skins"] = json::array({json{{"joints", {0}}}});
  b.addNode({{"mesh", mesh}, {"skin", 0}});
  b.doc["textures"] = json::array({json{{"source", 0}}});
  b.doc["images"] = json::array({json{{"uri", "never-decoded.png"}}});  // not a base colour: never read
  b.doc["cameras"] = json::array({json{{"type", "orthographic"},
                                       {"name", "ortho"},
                                       {"orthographic", {{"xmag", 1}, {"ymag", 1}, {"zfar", 10}, {"znear", 0.1}}}}});
  b.addNode({{"camera", 0}});
  b.doc["extensionsUsed"] = {"KHR_materials_sheen", "EXT_unknown_thing", "KHR_materials_specular"};
  b.doc["extensionsRequired"] = {"EXT_unknown_thing"};
  const SceneDescription s = loadGltfScene(b.write(testFolder(), "u", Packing::Glb));
  for (const char* expected :
       {"unsupported extension KHR_materials_sheen (ignored): /materials/0/extensions/KHR_materials_sheen, "
        "/materials/1/extensions/KHR_materials_sheen",
        "unsupported extension EXT_unknown_thing (ignored): /extensionsUsed/1",
        "REQUIRED extension EXT_unknown_thing is NOT supported", "/extensionsRequired/0",
        "normalTexture (ignored): /materials/0/normalTexture", "occlusionTexture (ignored): /materials/0/occlusionTexture",
        "emissiveTexture (ignored): /materials/0/emissiveTexture",
        "metallicRoughnessTexture (ignored): /materials/2/pbrMetallicRoughness/metallicRoughnessTexture",
        "alphaMode MASK/BLEND (rendered opaque): /materials/0/alphaMode",
        "textures on a TEXCOORD set other than 0 (texture ignored): /materials/3/pbrMetallicRoughness/baseColorTexture/texCoord",
        "unsupported extension KHR_texture_transform (ignored): "
        "/materials/3/pbrMetallicRoughness/baseColorTexture/extensions/KHR_texture_transform", "/accessors/0/sparse",
        "/meshes/0/primitives/0/targets", "/nodes/0/skin", "orthographic cameras (skipped): /cameras/0 (ortho)",
        "added camera \"auto\""}) {
    EXPECT_TRUE(hasWarningContaining(s, expected)) << expected;
  }
  // Each kind once: no two warning lines start alike.
  for (size_t i = 0; i < s.warnings.size(); ++i)
    for (size_t j = i + 1; j < s.warnings.size(); ++j)
      EXPECT_NE(s.warnings[i].substr(0, s.warnings[i].find(':')), s.warnings[j].substr(0, s.warnings[j].find(':')));
  EXPECT_FALSE(hasWarningContaining(s, "unsupported extension KHR_materials_specular"));
  EXPECT_EQ(s.materials[3].baseColorTexture, -1);
  EXPECT_EQ(s.cameras.size(), 1u);
  EXPECT_EQ(s.cameras[0].name, "auto");
}

// A 2 x 2 PNG: top row (255,128,0) (64,32,16), bottom row (10,200,255) (200,100,50) with alpha 0
// on the last texel (its colour must survive: no premultiplication).
std::vector<uint8_t> tinyPng(const std::filesystem::path& folder) {
  const auto path = folder / "tiny.png";
  const uint8_t texels[16] = {255, 128, 0, 255, 64, 32, 16, 255, 10, 200, 255, 255, 200, 100, 50, 0};
  auto out = OIIO::ImageOutput::create(path.string());
  EXPECT_TRUE(out);
  OIIO::ImageSpec spec(2, 2, 4, OIIO::TypeDesc::UINT8);
  spec.attribute("oiio:UnassociatedAlpha", 1);
  EXPECT_TRUE(out->open(path.string(), spec));
  EXPECT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, texels));
  out->close();
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), {});
}

class GltfTexture : public ::testing::TestWithParam<bool> {};  // external file or GLB bufferView

TEST_P(GltfTexture, BaseColorTextureIsSrgbDecodedTopRowFirst) {
  const auto folder = testFolder();
  const std::vector<uint8_t> png = tinyPng(folder);
  EXPECT_LT(png.size(), 2048u);
  GltfBuilder b;
  const int mat = b.addMaterial(
      {{"pbrMetallicRoughness", {{"metallicFactor", 0}, {"baseColorTexture", {{"index", 0}}}, {"baseColorFactor", {0.5, 1, 1, 1}}}}});
  b.addNode({{"mesh", b.addTriangleMesh(mat)}});
  if (GetParam()) {
    b.doc["images"] = json::array({json{{"uri", "tiny.png"}, {"name", "tiny"}}});
  } else {
    b.doc["images"] = json::array({json{{"bufferView", b.addView(png.data(), png.size())}, {"mimeType", "image/png"}, {"name", "tiny"}}});
  }
  b.doc["samplers"] = json::array({json{{"magFilter", 9728}, {"wrapS", 33071}, {"wrapT", 33648}}});
  b.doc["textures"] = json::array({json{{"source", 0}, {"sampler", 0}}});
  const SceneDescription s = loadGltfScene(b.write(folder, "t", GetParam() ? Packing::External : Packing::Glb));
  ASSERT_EQ(s.textures.size(), 1u);
  const Texture& t = s.textures[0];
  EXPECT_EQ(t.name, "tiny");
  ASSERT_EQ(t.width, 2);
  ASSERT_EQ(t.height, 2);
  const int expected[4][3] = {{255, 128, 0}, {64, 32, 16}, {10, 200, 255}, {200, 100, 50}};
  for (int i = 0; i < 4; ++i)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(t.rgb[size_t(3 * i + c)], srgb(expected[i][c]), 1e-6f) << i << " " << c;
  EXPECT_EQ(t.wrapS, TextureWrap::ClampToEdge);
  EXPECT_EQ(t.wrapT, TextureWrap::MirroredRepeat);
  EXPECT_TRUE(t.nearest);
  EXPECT_EQ(s.materials[0].baseColorTexture, 0);
  EXPECT_FLOAT_EQ(s.materials[0].baseColor.x, 0.5f);
}

INSTANTIATE_TEST_SUITE_P(ExternalAndEmbedded, GltfTexture, ::testing::Bool());

TEST(GltfLights, PunctualLightsInRadiometricUnits) {
  GltfBuilder b;
  b.addNode({{"mesh", b.addTriangleMesh()}});
  b.doc["extensions"]["KHR_lights_punctual"]["lights"] = json::array({
      json{{"type", "point"}, {"intensity", 683.0}, {"color", {1.0, 0.5, 0.25}}, {"name", "bulb"}},
      json{{"type", "spot"}, {"intensity", 68.3}, {"spot", {{"innerConeAngle", 0.2}, {"outerConeAngle", 0.5}}}, {"range", 10}},
      json{{"type", "directional"}, {"intensity", 1366.0}, {"color", {1, 1, 0.5}}},
  });
  const double h = std::sqrt(0.5);
  auto lightNode = [&](int light, json extra) {
    extra["extensions"] = {{"KHR_lights_punctual", {{"light", light}}}};
    b.addNode(extra);
  };
  lightNode(0, {{"translation", {1, 2, 3}}});
  lightNode(1, {{"translation", {0, 3, 0}}, {"rotation", {-h, 0, 0, h}}});  // -90 deg about X: -Z -> -Y
  lightNode(2, {{"rotation", {0, h, 0, h}}});                             // +90 deg about Y: -Z -> -X
  const SceneDescription s = loadGltfScene(b.write(testFolder(), "l", Packing::Glb));
  ASSERT_EQ(s.lights.size(), 3u);
  const auto& p = s.lights[0];
  EXPECT_EQ(p.kind, PunctualKind::Point);
  EXPECT_EQ(p.name, "bulb");
  EXPECT_NEAR(p.intensity.x, 1.0f, 1e-6f);  // 683 cd = 1 W/sr
  EXPECT_NEAR(p.intensity.y, 0.5f, 1e-6f);
  EXPECT_NEAR(p.intensity.z, 0.25f, 1e-6f);
  EXPECT_FLOAT_EQ(p.position.z, 3.0f);
  const auto& spot = s.lights[1];
  EXPECT_EQ(spot.kind, PunctualKind::Spot);
  EXPECT_NEAR(spot.intensity.x, 0.1f, 1e-6f);
  EXPECT_NEAR(spot.direction.y, -1.0f, 1e-6f);
  EXPECT_FLOAT_EQ(spot.innerConeAngle, 0.2f);
  EXPECT_FLOAT_EQ(spot.outerConeAngle, 0.5f);
  EXPECT_FLOAT_EQ(spot.position.y, 3.0f);
  const auto& sun = s.lights[2];
  EXPECT_EQ(sun.kind, PunctualKind::Directional);
  EXPECT_NEAR(sun.intensity.x, 2.0f, 1e-6f);  // 1366 lux = 2 W/m^2
  EXPECT_NEAR(sun.intensity.z, 1.0f, 1e-6f);
  EXPECT_NEAR(sun.direction.x, -1.0f, 1e-6f);
  EXPECT_TRUE(hasWarningContaining(s, "light range (ignored"));
  EXPECT_TRUE(hasWarningContaining(s, "/extensions/KHR_lights_punctual/lights/1/range"));
}

TEST(GltfCameras, PerspectiveFromNodeAndSelection) {
  GltfBuilder b;
  b.addNode({{"mesh", b.addTriangleMesh()}});
  b.doc["cameras"] = json::array({json{{"type", "perspective"}, {"name", "front"}, {"perspective", {{"yfov", 0.7}, {"aspectRatio", 1.5}, {"znear", 0.1}}}},
                                  json{{"type", "perspective"}, {"perspective", {{"yfov", 0.5}, {"znear", 0.1}}}}});
  const double h = std::sqrt(0.5);
  b.addNode({{"camera", 0}, {"translation", {0, 1, 5}}});
  b.addNode({{"camera", 1}, {"name", "side"}, {"translation", {5, 0, 0}}, {"rotation", {0, h, 0, h}}});
  const auto file = b.write(testFolder(), "cams", Packing::Embedded);
  const SceneDescription s = loadGltfScene(file);
  ASSERT_EQ(s.cameras.size(), 2u);
  EXPECT_EQ(s.cameras[0].name, "front");
  EXPECT_FLOAT_EQ(s.cameras[0].yfov, 0.7f);
  EXPECT_FLOAT_EQ(s.cameras[0].aspectRatio, 1.5f);
  EXPECT_FLOAT_EQ(s.cameras[0].position.z, 5.0f);
  EXPECT_NEAR(s.cameras[0].forward.z, -1.0f, 1e-6f);
  EXPECT_NEAR(s.cameras[0].up.y, 1.0f, 1e-6f);
  EXPECT_EQ(s.cameras[1].name, "side");  // no camera name: the node's
  EXPECT_NEAR(s.cameras[1].forward.x, -1.0f, 1e-6f);
  EXPECT_NEAR(s.cameras[1].up.y, 1.0f, 1e-6f);
  EXPECT_EQ(s.cameras[1].aspectRatio, 0.0f);

  EXPECT_EQ(&selectCamera(s, ""), &s.cameras[0]);
  EXPECT_EQ(&selectCamera(s, "side"), &s.cameras[1]);
  EXPECT_EQ(&selectCamera(s, "1"), &s.cameras[1]);
  EXPECT_EQ(&selectCamera(s, "0"), &s.cameras[0]);
  for (const char* bad : {"nosuch", "2", "-1"}) {
    const std::string msg = inputErrorOf([&] { selectCamera(s, bad); });
    EXPECT_NE(msg.find("cams.gltf"), std::string::npos) << msg;
    EXPECT_NE(msg.find("\"front\""), std::string::npos) << msg;
    EXPECT_NE(msg.find("\"side\""), std::string::npos) << msg;
  }
}

TEST(GltfCameras, AutoCameraSeesTheWholeBox) {
  GltfBuilder b;
  const int pos = b.addVec3({-3, 0, -1, 5, 0, -1, 5, 2, 4, -3, 2, 4});
  b.addNode({{"mesh", b.addMesh({{"POSITION", pos}}, b.addIndices<uint8_t>({0, 1, 2, 0, 2, 3}))}});
  const SceneDescription s = loadGltfScene(b.write(testFolder(), "auto", Packing::Glb));
  ASSERT_EQ(s.cameras.size(), 1u);
  const Camera& c = s.cameras[0];
  EXPECT_EQ(c.name, "auto");
  EXPECT_NEAR(c.yfov, 40.0f * kPi / 180.0f, 1e-6f);
  EXPECT_NEAR(dot(c.forward, c.up), 0.0f, 1e-6f);
  EXPECT_GT(c.up.y, 0.0f);
  const Bounds3 box = s.bounds();
  const Vec3 toCentre = normalize(box.center() - c.position);
  EXPECT_GT(dot(toCentre, c.forward), 0.99999f);  // looks at the centre
  const Vec3 right = cross(c.forward, c.up);
  const float tanHalf = std::tan(0.5f * c.yfov);
  for (int k = 0; k < 8; ++k) {
    const Vec3 corner(k & 1 ? box.upper.x : box.lower.x, k & 2 ? box.upper.y : box.lower.y,
                      k & 4 ? box.upper.z : box.lower.z);
    const Vec3 d = corner - c.position;
    const float depth = dot(d, c.forward);
    ASSERT_GT(depth, 0.0f);
    EXPECT_LT(std::abs(dot(d, c.up)) / depth, tanHalf) << "corner " << k;     // vertical
    EXPECT_LT(std::abs(dot(d, right)) / depth, tanHalf) << "corner " << k;  // horizontal, aspect 1
  }
}

}  // namespace
}  // namespace twopass::gltf_test
