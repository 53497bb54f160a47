// Participating media from glTF: KHR_materials_volume (sigma_a = ln(1/c)/d), the draft
// KHR_materials_volume_scatter (the multi-scatter colour -> single-scatter albedo fit),
// TWOPASS_materials_medium and TWOPASS_scene_medium, every validation error with its JSON
// pointer and the closed-mesh check.
#include <cmath>
#include <iterator>
#include <regex>

#include "scene/gltf/gltf_media.h"
#include "tests/gltf/gltf_test_util.h"

namespace twopass::gltf_test {
namespace {

using gltf_detail::multiscatterAlbedo;
using gltf_detail::singleScatterAlbedo;


// A cube of edge 1 from the origin: 8 shared corners, 12 triangles counter-clockwise seen
// from outside.
const std::vector<float> kCubeCorners = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 0, 0, 1, 1, 0, 1, 0, 1, 1, 1, 1, 1};
const std::vector<uint16_t> kCubeTriangles = {0, 4, 6, 0, 6, 2, 1, 3, 7, 1, 7, 5, 0, 1, 5, 0, 5, 4,
                                              2, 6, 7, 2, 7, 3, 0, 2, 3, 0, 3, 1, 4, 5, 7, 4, 7, 6};

struct CubeOptions {
  bool splitCorners = false;  // every triangle its own three vertices, as at seams
  size_t dropTriangles = 0;   // leave the last triangles out (an open mesh)
  bool inward = false;        // every triangle wound the other way
  bool flipOne = false;       // only the first triangle wound the other way
};

int addCube(GltfBuilder& b, int material, const std::string& name, CubeOptions o = {}) {
  std::vector<uint16_t> tri(kCubeTriangles.begin(), kCubeTriangles.end() - long(3 * o.dropTriangles));
  for (size_t t = 0; t < tri.size() / 3; ++t)
    if (o.inward || (o.flipOne && t == 0)) std::swap(tri[3 * t + 1], tri[3 * t + 2]);
  int mesh;
  if (o.splitCorners) {
    std::vector<float> xyz;
    for (uint16_t v : tri) xyz.insert(xyz.end(), &kCubeCorners[3 * v], &kCubeCorners[3 * v] + 3);
    mesh = b.addMesh({{"POSITION", b.addVec3(xyz)}}, -1, material);
  } else {
    mesh = b.addMesh({{"POSITION", b.addVec3(kCubeCorners)}}, b.addIndices(tri), material);
  }
  b.doc["meshes"][size_t(mesh)]["name"] = name;
  return mesh;
}

json glass(const std::string& name, json extensions) {
  extensions["KHR_materials_transmission"] = {{"transmissionFactor", 1}};
  return {{"name", name},
          {"pbrMetallicRoughness", {{"metallicFactor", 0}, {"roughnessFactor", 0}}},
          {"extensions", extensions}};
}

json volume(std::vector<double> colour, double distance, double thickness = 0.1) {
  return {{"thicknessFactor", thickness}, {"attenuationColor", colour}, {"attenuationDistance", distance}};
}

// A floor triangle (which has normals, so normal-less meshes take the flat-shaded path)
// and one cube of `material`.
SceneDescription loadCube(const json& material, CubeOptions o = {}, const std::string& meshName = "wine") {
  GltfBuilder b;
  b.addNode({{"mesh", b.addTriangleMesh()}});
  b.addNode({{"mesh", addCube(b, b.addMaterial(material), meshName, o)}});
  return loadGltfScene(b.write(testFolder(), "m", Packing::Glb));
}

void expectRgb(Rgb actual, Rgb expected, float tolerance = 1e-6f) {
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(actual[c], expected[c], tolerance * std::max(1.0f, std::abs(expected[c]))) << c;
}


TEST(GltfMedia, KhrVolumeIsAbsorptionFromAttenuation) {
  const SceneDescription s = loadCube(glass("wine", {{"KHR_materials_volume", volume({0.5, 0.25, 1.0}, 0.2)}}));
  ASSERT_EQ(s.media.size(), 1u);
  const HomogeneousMedium& m = s.media[0];
  EXPECT_EQ(m.name, "wine");
  expectRgb(m.sigmaA, {float(std::log(2.0) / 0.2), float(std::log(4.0) / 0.2), 0.0f});
  EXPECT_FALSE(std::signbit(m.sigmaA.z));  // ln(1/1) is +0, not -0
  expectRgb(m.sigmaS, Rgb(0.0f));
  EXPECT_EQ(m.g, 0.0f);
  EXPECT_EQ(s.materials[0].interiorMedium, 0u);
  EXPECT_EQ(s.materials[0].kind, MaterialKind::Dielectric);
  EXPECT_EQ(s.sceneMedium, kVacuum);
  EXPECT_EQ(s.materials.back().interiorMedium, kVacuum);  // the default material of the floor
  EXPECT_FALSE(hasWarningContaining(s, "/materials/0"));  // a medium loads without complaint
  EXPECT_FALSE(hasWarningContaining(s, "unsupported extension"));
}

TEST(GltfMedia, DefaultAttenuationIsAClearVolume) {
  const SceneDescription s = loadCube(glass("clear", {{"KHR_materials_volume", {{"thicknessFactor", 1}}}}));
  ASSERT_EQ(s.media.size(), 1u);  // a volume (for nesting), with nothing in it
  expectRgb(s.media[0].sigmaT(), Rgb(0.0f));
}

TEST(GltfMedia, VolumeScatterSplitsExtinctionByTheSingleScatterAlbedo) {
  for (const char* key : {"multiscatterColor", "multiscatterColorFactor"}) {  // the draft's two spellings
    const SceneDescription s = loadCube(glass("milk", {{"KHR_materials_volume", volume({0.5, 0.5, 0.5}, 1.0)},
                                                       {"KHR_materials_volume_scatter",
                                                        {{key, {0.0, 0.5, 1.0}}, {"scatterAnisotropy", 0.3}}}}));
    ASSERT_EQ(s.media.size(), 1u) << key;
    const HomogeneousMedium& m = s.media[0];
    const float sigmaT = float(std::log(2.0));  // the attenuation is the extinction now, not only absorption
    expectRgb(m.sigmaT(), Rgb(sigmaT));
    expectRgb(m.sigmaS, {0.0f, sigmaT * 0.9117088547f, sigmaT});
    expectRgb(m.sigmaA, {sigmaT, sigmaT * (1 - 0.9117088547f), 0.0f}, 1e-5f);
    EXPECT_FLOAT_EQ(m.g, 0.3f);
  }
}

TEST(GltfMedia, MultiscatterConversionKnownValuesAndRoundTrip) {
  // Kulla & Conty 2017, rho_ss = 1 - (4.09712 + 4.20863 A - sqrt(9.59217 + 41.6808 A + 17.7126 A^2))^2,
  // evaluated in double precision outside the code.
  EXPECT_NEAR(singleScatterAlbedo(0.2), 0.6133572463, 1e-9);
  EXPECT_NEAR(singleScatterAlbedo(0.5), 0.9117088547, 1e-9);
  EXPECT_NEAR(singleScatterAlbedo(0.8), 0.9905887797, 1e-9);
  EXPECT_EQ(singleScatterAlbedo(0.0), 0.0);  // black: no scattering
  EXPECT_EQ(singleScatterAlbedo(1.0), 1.0);  // white: no absorption
  EXPECT_EQ(multiscatterAlbedo(0.0), 0.0);
  EXPECT_EQ(multiscatterAlbedo(1.0), 1.0);
  double previous = 0;
  for (int i = 1; i < 100; ++i) {
    const double a = i / 100.0;
    const double ss = singleScatterAlbedo(a);
    EXPECT_GT(ss, previous) << a;  // increasing, and always above the multi-scatter albedo
    EXPECT_GT(ss, a) << a;
    previous = ss;
    EXPECT_NEAR(multiscatterAlbedo(ss), a, 1e-9) << a;                       // colour -> albedo -> colour
    EXPECT_NEAR(singleScatterAlbedo(multiscatterAlbedo(a)), a, 1e-9) << a;  // albedo -> colour -> albedo
  }
}

TEST(GltfMedia, OwnExtensionGivesExactCoefficientsAndOverridesKhrVolume) {
  const SceneDescription s = loadCube(
      glass("tea", {{"KHR_materials_volume", volume({0.5, 0.5, 0.5}, 0.1)},
                    {"KHR_materials_ior", {{"ior", 1.0}}},
                    {"TWOPASS_materials_medium", {{"sigmaA", {1, 2, 3}}, {"sigmaS", {0.5, 0.25, 0}}, {"g", -0.2}}}}));
  ASSERT_EQ(s.media.size(), 1u);
  expectRgb(s.media[0].sigmaA, {1, 2, 3});
  expectRgb(s.media[0].sigmaS, {0.5f, 0.25f, 0});
  EXPECT_FLOAT_EQ(s.media[0].g, -0.2f);
  EXPECT_FLOAT_EQ(s.materials[0].ior, 1.0f);  // an invisible boundary: a volume-only material
}

TEST(GltfMedia, SceneMediumFillsTheScene) {
  GltfBuilder b;
  b.addNode({{"mesh", b.addTriangleMesh()}});
  b.doc["scenes"][0]["extensions"]["TWOPASS_scene_medium"] = {{"sigmaA", {0.01, 0.01, 0.01}},
                                                               {"sigmaS", {0.1, 0.2, 0.3}}};
  b.doc["extensionsUsed"] = {"TWOPASS_scene_medium"};
  const SceneDescription s = loadGltfScene(b.write(testFolder(), "m", Packing::Embedded));
  ASSERT_EQ(s.media.size(), 1u);
  EXPECT_EQ(s.sceneMedium, 0u);
  EXPECT_EQ(s.media[0].name, "scene");
  expectRgb(s.media[0].sigmaS, {0.1f, 0.2f, 0.3f});
  EXPECT_EQ(s.media[0].g, 0.0f);
  EXPECT_FALSE(hasWarningContaining(s, "TWOPASS_scene_medium"));
  EXPECT_FALSE(hasWarningContaining(s, "unsupported extension"));
}

TEST(GltfMedia, EachMaterialAndTheSceneGetTheirOwnMedium) {
  GltfBuilder b;
  const json a = glass("a", {{"KHR_materials_volume", volume({0.5, 0.5, 0.5}, 1)}});
  b.addNode({{"mesh", addCube(b, b.addMaterial(a), "a")}});
  b.addNode({{"mesh", addCube(b, b.addMaterial(glass("b", {{"TWOPASS_materials_medium", json::object()}})), "b")}});
  b.doc["scenes"][0]["extensions"]["TWOPASS_scene_medium"] = {{"sigmaS", {1, 1, 1}}};
  const SceneDescription s = loadGltfScene(b.write(testFolder(), "m", Packing::Glb));
  ASSERT_EQ(s.media.size(), 3u);
  EXPECT_EQ(s.materials[0].interiorMedium, 0u);
  EXPECT_EQ(s.materials[1].interiorMedium, 1u);
  EXPECT_EQ(s.sceneMedium, 2u);
}

TEST(GltfMedia, ThinWalledAndOpaqueMaterialsHaveNoMedium) {
  GltfBuilder b;
  const json thin = glass("thin", {{"KHR_materials_volume", volume({0.5, 0.5, 0.5}, 1, 0.0)}});
  const json wall = {{"name", "wall"},
                     {"pbrMetallicRoughness", {{"metallicFactor", 0}}},
                     {"extensions", {{"TWOPASS_materials_medium", {{"sigmaA", {1, 1, 1}}}}}}};
  b.addNode({{"mesh", b.addTriangleMesh(b.addMaterial(thin))}});  // open meshes: no volume, no check
  b.addNode({{"mesh", b.addTriangleMesh(b.addMaterial(wall))}});
  const SceneDescription s = loadGltfScene(b.write(testFolder(), "m", Packing::Glb));
  EXPECT_TRUE(s.media.empty());
  EXPECT_EQ(s.materials[0].interiorMedium, kVacuum);
  EXPECT_EQ(s.materials[1].interiorMedium, kVacuum);
  EXPECT_TRUE(hasWarningContaining(
      s, "thicknessFactor 0 (thin-walled: no medium): /materials/0/extensions/KHR_materials_volume"));
  EXPECT_TRUE(hasWarningContaining(
      s, "media inside materials that are not glass (ignored: light never enters): /materials/1 (wall)"));
}

TEST(GltfMedia, ZeroAttenuationColourIsClampedWithAWarning) {
  const SceneDescription s = loadCube(glass("red", {{"KHR_materials_volume", volume({1, 0, 0}, 0.5)}}));
  ASSERT_EQ(s.media.size(), 1u);
  expectRgb(s.media[0].sigmaA, {0, float(std::log(1e6) / 0.5), float(std::log(1e6) / 0.5)}, 1e-5f);
  EXPECT_TRUE(hasWarningContaining(s, "attenuationColor channels below 1e-6 (clamped to 1e-6)"));
}

struct BadMedium {
  json extensions;   // of /materials/0 (glass added); null: `scene` is the scene's medium
  json scene;        // TWOPASS_scene_medium
  std::string where;
  std::string what;
};

class GltfMediaErrors : public ::testing::TestWithParam<BadMedium> {};

TEST_P(GltfMediaErrors, NameTheJsonPointer) {
  const BadMedium& c = GetParam();
  GltfBuilder b;
  const int material = b.addMaterial(glass("w", c.extensions.is_null() ? json::object() : c.extensions));
  b.addNode({{"mesh", addCube(b, material, "w")}});
  if (!c.scene.is_null()) b.doc["scenes"][0]["extensions"]["TWOPASS_scene_medium"] = c.scene;
  const auto file = b.write(testFolder(), "bad", Packing::Embedded);
  const std::string message = inputErrorOf([&] { loadGltfScene(file); });
  EXPECT_NE(message.find("bad.gltf: " + c.where + ": " + c.what), std::string::npos) << message;
}

const std::string kOwn = "/materials/0/extensions/TWOPASS_materials_medium";
const std::string kKhr = "/materials/0/extensions/KHR_materials_volume";
const std::string kScatterPath = "/materials/0/extensions/KHR_materials_volume_scatter";
json own(json medium) { return {{"TWOPASS_materials_medium", medium}}; }
json khr(json v, json scatter = nullptr) {
  json e = {{"KHR_materials_volume", v}};
  if (!scatter.is_null()) e["KHR_materials_volume_scatter"] = scatter;
  return e;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, GltfMediaErrors,
    ::testing::Values(
        BadMedium{own({{"sigmaA", {0, -1, 0}}}), nullptr, kOwn + "/sigmaA/1", "-1 must be a finite number >= 0 (1/m)"},
        // JSON has no NaN: writers put null in its place.
        BadMedium{own({{"sigmaS", {0, 0, nullptr}}}), nullptr, kOwn + "/sigmaS/2", "must be a number"},
        BadMedium{own({{"sigmaS", {1, 1}}}), nullptr, kOwn + "/sigmaS", "must be an array of 3 numbers"},
        BadMedium{own({{"sigmaA", {1e300, 0, 0}}}), nullptr, kOwn + "/sigmaA/0", "1e+300 is too large"},
        BadMedium{own({{"g", 1.0}}), nullptr, kOwn + "/g", "1 must lie in (-1, 1)"},
        BadMedium{own({{"g", -1.5}}), nullptr, kOwn + "/g", "-1.5 must lie in (-1, 1)"},
        BadMedium{own({{"g", "forward"}}), nullptr, kOwn + "/g", "must be a number"},
        BadMedium{own({{"sigma_a", {1, 1, 1}}}), nullptr, kOwn + "/sigma_a",
                  "unknown member (expected sigmaA, sigmaS, g)"},
        BadMedium{own(json::array()), nullptr, kOwn, "must be an object"},
        BadMedium{khr(volume({0.5, 0.5, 0.5}, 0.0)), nullptr, kKhr + "/attenuationDistance", "0 must be > 0 (metres)"},
        BadMedium{khr(volume({0.5, 0.5, 0.5}, -2.0)), nullptr, kKhr + "/attenuationDistance", "-2 must be > 0"},
        BadMedium{khr(volume({0.5, 1.5, 0.5}, 1.0)), nullptr, kKhr + "/attenuationColor/1", "1.5 is not in [0,1]"},
        BadMedium{khr(volume({0.5, 0.5, -0.1}, 1.0)), nullptr, kKhr + "/attenuationColor/2", "-0.1 is not in [0,1]"},
        BadMedium{khr(volume({0.5, 0.5, 0.5}, 1.0, -1.0)), nullptr, kKhr + "/thicknessFactor", "-1 must be >= 0"},
        BadMedium{khr(volume({0.5, 0.5, 0.5}, 1.0), {{"multiscatterColor", {0.5, 2, 0}}}), nullptr,
                  kScatterPath + "/multiscatterColor/1", "2 is not in [0,1]"},
        BadMedium{khr(volume({0.5, 0.5, 0.5}, 1.0), {{"scatterAnisotropy", -1}}), nullptr,
                  kScatterPath + "/scatterAnisotropy", "-1 must lie in (-1, 1)"},
        // Validated even where TWOPASS_materials_medium gives the coefficients.
        BadMedium{json{{"KHR_materials_volume", volume({0.5, 0.5, 0.5}, 0.0)},
                       {"TWOPASS_materials_medium", json::object()}},
                  nullptr, kKhr + "/attenuationDistance", "0 must be > 0"},
        BadMedium{nullptr, {{"sigmaS", {1, 1, -3}}}, "/scenes/0/extensions/TWOPASS_scene_medium/sigmaS/2",
                  "-3 must be"},
        BadMedium{nullptr, {{"g", 1}}, "/scenes/0/extensions/TWOPASS_scene_medium/g", "1 must lie in (-1, 1)"}));

TEST(GltfMedia, OverflowingCoefficientIsRefused) {
  GltfBuilder b;
  b.addNode({{"mesh", addCube(b, b.addMaterial(glass("w", own({{"sigmaA", {7777777, 0, 0}}}))), "w")}});
  const auto file = b.write(testFolder(), "inf", Packing::Embedded);
  std::ifstream in(file);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  ASSERT_NE(text.find("7777777"), std::string::npos);
  writeText(file, text.replace(text.find("7777777"), 7, "1e999"));  // JSON has no inf: an overflowing literal
  const std::string message = inputErrorOf([&] { loadGltfScene(file); });
  // Refused while reading the JSON, naming the line and column, before any medium is made.
  const std::regex lineColumn(".*inf\\.gltf:[0-9]+:[0-9]+: malformed JSON: number out of range '1e999'.*");
  EXPECT_TRUE(std::regex_match(message, lineColumn)) << message;
}

TEST(GltfMedia, ClosedCubeIsAcceptedIndexedSplitAndMirrored) {
  const json wine = glass("wine", own({{"sigmaA", {1, 1, 1}}}));
  EXPECT_EQ(loadCube(wine).media.size(), 1u);
  EXPECT_EQ(loadCube(wine, {.splitCorners = true}).media.size(), 1u);  // welded by position
  GltfBuilder b;
  b.addNode({{"mesh", addCube(b, b.addMaterial(wine), "wine")}, {"scale", {-1, 1, 1}}});  // winding flipped back
  EXPECT_EQ(loadGltfScene(b.write(testFolder(), "mirrored", Packing::Glb)).media.size(), 1u);
}

TEST(GltfMedia, OpenMeshIsRefusedNamingTheMesh) {
  const json wine = glass("wine", own({{"sigmaA", {1, 1, 1}}}));
  const std::string prefix = "/meshes/1 (\"wine\"): the volume of material 'wine' is not closed: ";
  std::string message = inputErrorOf([&] { loadCube(wine, {.dropTriangles = 1}); });
  EXPECT_NE(message.find(prefix + "3 open edges"), std::string::npos) << message;
  message = inputErrorOf([&] { loadCube(wine, {.splitCorners = true, .dropTriangles = 2}); });
  EXPECT_NE(message.find(prefix + "4 open edges"), std::string::npos) << message;
  message = inputErrorOf([&] { loadCube(wine, {.flipOne = true}); });
  EXPECT_NE(message.find(prefix + "3 edges whose two triangles disagree in orientation"), std::string::npos) << message;
  // KHR_materials_volume with thicknessFactor > 0 marks a closed volume as well.
  message = inputErrorOf([&] { loadCube(glass("wine", khr(volume({1, 1, 1}, 1))), {.dropTriangles = 1}, ""); });
  EXPECT_NE(message.find("/meshes/1: the volume of material 'wine' is not closed: 3 open edges"), std::string::npos)
      << message;
}

TEST(GltfMedia, InsideOutOrFlatVolumesAreRefused) {
  const json wine = glass("wine", own({{"sigmaA", {1, 1, 1}}}));
  std::string message = inputErrorOf([&] { loadCube(wine, {.inward = true}); });
  EXPECT_NE(message.find("/meshes/1 (\"wine\"): the volume of material 'wine' faces inwards"), std::string::npos)
      << message;
  GltfBuilder b;  // one triangle, both windings: closed by the edge rule, but flat
  const int pos = b.addVec3({0, 0, 0, 1, 0, 0, 0, 1, 0});
  const int both = b.addIndices<uint16_t>({0, 1, 2, 0, 2, 1});
  b.addNode({{"mesh", b.addMesh({{"POSITION", pos}}, both, b.addMaterial(wine))}});
  message = inputErrorOf([&] { loadGltfScene(b.write(testFolder(), "flat", Packing::Glb)); });
  EXPECT_NE(message.find("/meshes/0: the volume of material 'wine' encloses no volume"), std::string::npos) << message;
}

}  // namespace
}  // namespace twopass::gltf_test
