// Non-finite numbers and absurd sizes (issue 26): each refused with an InputError naming the
// file and the place (the accessor, the JSON pointer, or line:column for a number JSON cannot
// hold), and sizes refused before anything of that size is allocated.
#include <cmath>
#include <fstream>
#include <limits>

#include "tests/gltf/gltf_test_util.h"

namespace twopass::gltf_test {
namespace {

void expectMessage(const std::string& msg, const std::vector<std::string>& parts) {
  for (const std::string& p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' missing in: " << msg;
}

// A triangle (a diffuse emitter) and a glass tetrahedron with a volume, a point light and a
// camera: a place for every number the cases below spoil.
GltfBuilder fullScene() {
  GltfBuilder b;
  const int lamp = b.addMaterial({{"name", "lamp"},
                                  {"pbrMetallicRoughness", {{"baseColorFactor", {0.8, 0.8, 0.8, 1}}, {"metallicFactor", 0}}},
                                  {"emissiveFactor", {1, 1, 1}},
                                  {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 2}}}}}});
  const int glass = b.addMaterial(
      {{"name", "glass"},
       {"pbrMetallicRoughness", {{"metallicFactor", 0}, {"roughnessFactor", 0}}},
       {"extensions",
        {{"KHR_materials_transmission", {{"transmissionFactor", 1}}},
         {"KHR_materials_ior", {{"ior", 1.5}}},
         {"KHR_materials_volume", {{"thicknessFactor", 1}, {"attenuationDistance", 2}, {"attenuationColor", {0.5, 0.5, 0.5}}}}}}});
  b.addNode({{"mesh", b.addTriangleMesh(lamp)}, {"translation", {0, 0, 0}}, {"rotation", {0, 0, 0, 1}}, {"scale", {1, 1, 1}}});
  // A closed tetrahedron (outward faces): a volume needs a closed mesh.
  const int tetra = b.addMesh({{"POSITION", b.addVec3({0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1})}},
                              b.addIndices<uint16_t>({0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3}), glass);
  b.addNode({{"mesh", tetra}, {"translation", {0, 0, -2}}});
  b.addNode({{"camera", 0}, {"translation", {0, 0, 3}}});
  b.addNode({{"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}, {"translation", {0, 0, 1}}});
  b.doc["cameras"] = json::array({json{{"type", "perspective"}, {"perspective", {{"yfov", 0.8}, {"aspectRatio", 1.0}, {"znear", 0.01}}}}});
  b.doc["extensions"]["KHR_lights_punctual"]["lights"] = json::array({json{{"type", "point"}, {"intensity", 10}, {"color", {1, 1, 1}}}});
  b.doc["extensionsUsed"] = {"KHR_lights_punctual", "KHR_materials_emissive_strength", "KHR_materials_transmission",
                             "KHR_materials_ior", "KHR_materials_volume"};
  return b;
}

TEST(GltfLimits, TheFullSceneLoads) {
  const SceneDescription s = loadGltfScene(fullScene().write(testFolder(), "full", Packing::Embedded));
  EXPECT_EQ(s.geometry.triangleCount(), 5u);
  EXPECT_EQ(s.lights.size(), 1u);
  EXPECT_EQ(s.cameras.size(), 1u);
  EXPECT_EQ(s.media.size(), 1u);
  EXPECT_EQ(s.materials.at(1).kind, MaterialKind::Dielectric);
}

// A NaN or an infinity in a vertex attribute: the loader names the accessor and the element.
TEST(GltfLimits, NonFiniteVertexAttributesNameTheAccessor) {
  struct Case {
    int accessor;
    size_t byteInView;
    const char* attribute;
  };
  // fullScene's accessors: 0 POSITION, 1 NORMAL, 2 TEXCOORD_0, 3 indices (first triangle).
  for (const Case c : {Case{0, 16, "POSITION element 1"}, Case{1, 8, "NORMAL element 0"},
                       Case{2, 20, "TEXCOORD_0 element 2"}})
    for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                      -std::numeric_limits<float>::infinity()}) {
      GltfBuilder b = fullScene();
      const size_t view = b.doc["accessors"][c.accessor]["bufferView"].get<size_t>();
      std::memcpy(&b.bin[b.doc["bufferViews"][view]["byteOffset"].get<size_t>() + c.byteInView], &bad, 4);
      const std::string msg = inputErrorOf([&] { loadGltfScene(b.write(testFolder(), "bad", Packing::Glb)); });
      expectMessage(msg, {"bad.glb: /accessors/" + std::to_string(c.accessor) + ": ", c.attribute, "not finite"});
    }
}

TEST(GltfLimits, AnIndexPastTheVerticesNamesThePrimitiveAndAccessor) {
  GltfBuilder b = fullScene();
  const uint32_t huge = 0xFFFFFFFFu;  // as UNSIGNED_SHORT the first index reads 65535
  const size_t view = b.doc["accessors"][3]["bufferView"].get<size_t>();
  std::memcpy(&b.bin[b.doc["bufferViews"][view]["byteOffset"].get<size_t>()], &huge, 2);
  expectMessage(inputErrorOf([&] { loadGltfScene(b.write(testFolder(), "idx", Packing::Glb)); }),
                {"idx.glb: /meshes/0/primitives/0: ", "index 65535", "/accessors/3", "POSITION has 3 vertices"});
}

// A number put at a JSON pointer of fullScene(), and the place the message must name.
struct SpoiltNumber {
  std::string pointer;
  std::string expected;  // for a finite number too large for what it feeds
};

void PrintTo(const SpoiltNumber& c, std::ostream* os) { *os << c.pointer; }

const std::vector<SpoiltNumber> kSpoiltNumbers = {
    {"/nodes/0/matrix/0", "/nodes/0: the world transform makes positions infinite"},
    {"/nodes/0/translation/0", "/nodes/0: the world transform makes positions infinite"},
    {"/nodes/0/rotation/0", "/nodes/0/rotation: is not a unit quaternion"},
    {"/nodes/0/scale/1", "/nodes/0: the world transform makes positions infinite"},
    {"/materials/0/pbrMetallicRoughness/baseColorFactor/1", "/materials/0/pbrMetallicRoughness/baseColorFactor: "},
    {"/materials/0/pbrMetallicRoughness/metallicFactor", "/materials/0/pbrMetallicRoughness/metallicFactor: "},
    {"/materials/0/emissiveFactor/2", "/materials/0/emissiveFactor: "},
    {"/materials/0/extensions/KHR_materials_emissive_strength/emissiveStrength",
     "/materials/0/extensions/KHR_materials_emissive_strength/emissiveStrength: is not finite"},
    {"/materials/1/extensions/KHR_materials_ior/ior", "/materials/1/extensions/KHR_materials_ior/ior: must be a finite"},
    {"/materials/1/extensions/KHR_materials_volume/attenuationColor/0",
     "/materials/1/extensions/KHR_materials_volume/attenuationColor/0: "},
    {"/materials/1/extensions/KHR_materials_volume/thicknessFactor", ""},  // any finite thickness is a closed mesh
    {"/extensions/KHR_lights_punctual/lights/0/intensity", "/extensions/KHR_lights_punctual/lights/0/intensity: is too large"},
    {"/extensions/KHR_lights_punctual/lights/0/color/0", "/extensions/KHR_lights_punctual/lights/0/color: "},
    {"/cameras/0/perspective/yfov", "/cameras/0/perspective/yfov: must lie in (0, pi)"},
    {"/cameras/0/perspective/aspectRatio", "/cameras/0/perspective/aspectRatio: must be a finite positive number"},
};

// `token` written in place of the number at `pointer` (text, since a JSON library writes no
// number it cannot hold).
std::filesystem::path writeWithNumber(const std::string& pointer, const std::string& token, const std::string& stem) {
  GltfBuilder b = fullScene();
  if (pointer.find("/matrix/") != std::string::npos) {  // a matrix instead of TRS
    for (const char* key : {"translation", "rotation", "scale"}) b.doc["nodes"][0].erase(key);
    b.doc["nodes"][0]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  }
  b.doc[json::json_pointer(pointer)] = 7777.25;
  const auto folder = testFolder();
  const auto file = b.write(folder, stem, Packing::Embedded);
  std::ifstream in(file);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t at = text.find("7777.25");
  EXPECT_NE(at, std::string::npos);
  EXPECT_EQ(text.find("7777.25", at + 1), std::string::npos);
  text.replace(at, 7, token);
  writeText(file, text);
  return file;
}

class GltfSpoiltNumber : public testing::TestWithParam<SpoiltNumber> {};

// Infinity cannot be written in JSON; the nearest a file gets is a number past a double's
// range, which the parser refuses with its line and column.
TEST_P(GltfSpoiltNumber, PastADoublesRangeIsRefusedWithLineAndColumn) {
  const auto file = writeWithNumber(GetParam().pointer, "1e999", "inf");
  const std::string msg = inputErrorOf([&] { loadGltfScene(file); });
  expectMessage(msg, {"inf.gltf:", "number out of range '1e999'"});
}

// A finite double past a float's range (or far outside what the number means).
TEST_P(GltfSpoiltNumber, PastAFloatsRangeNamesTheJsonPointer) {
  const auto file = writeWithNumber(GetParam().pointer, "1e300", "huge");
  if (GetParam().expected.empty()) {
    EXPECT_NO_THROW(loadGltfScene(file));
    return;
  }
  expectMessage(inputErrorOf([&] { loadGltfScene(file); }), {"huge.gltf: " + GetParam().expected});
}

INSTANTIATE_TEST_SUITE_P(EveryNumber, GltfSpoiltNumber, testing::ValuesIn(kSpoiltNumbers),
                         [](const testing::TestParamInfo<SpoiltNumber>& info) {
                           std::string name;
                           for (char c : info.param.pointer) name += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
                           return name;
                         });

TEST(GltfLimits, NonFiniteMediumCoefficientsNameTheirPointer) {
  GltfBuilder b = fullScene();
  b.doc["scenes"][0]["extensions"]["TWOPASS_scene_medium"] = {{"sigmaA", {0.01, 7777.25, 0.01}}, {"sigmaS", {0, 0, 0}}};
  b.doc["extensionsUsed"].push_back("TWOPASS_scene_medium");
  const auto file = b.write(testFolder(), "medium", Packing::Embedded);
  std::ifstream in(file);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text.replace(text.find("7777.25"), 7, "1e300");
  writeText(file, text);
  expectMessage(inputErrorOf([&] { loadGltfScene(file); }),
                {"medium.gltf: /scenes/0/extensions/TWOPASS_scene_medium/sigmaA/1: ", "too large"});
  GltfBuilder v = fullScene();
  v.doc["materials"][1]["extensions"]["KHR_materials_volume"]["attenuationDistance"] = 1e-300;
  expectMessage(inputErrorOf([&] { loadGltfScene(v.write(testFolder(), "thin", Packing::Embedded)); }),
                {"thin.gltf: /materials/1/extensions/KHR_materials_volume/attenuationDistance: ", "too small"});
}

// --- Absurd sizes -------------------------------------------------------------------------


// Billions of vertices claimed by an accessor over a 36-byte view.
TEST(GltfLimits, BillionsOfVerticesAreRefusedNamingTheAccessor) {
  GltfBuilder b = fullScene();
  b.doc["accessors"][0]["count"] = 3'000'000'000ull;
  const auto file = b.write(testFolder(), "billions", Packing::Glb);
  expectMessage(inputErrorWithin(kLoaderHeadroomBytes, [&] { loadGltfScene(file); }),
                {"billions.glb: /accessors/0: out of range: 3000000000 elements"});
}

// A count past 32 bits, and one whose byte size wraps 64 bits (count x 12 mod 2^64 is small).
TEST(GltfLimits, CountsPastThirtyTwoAndSixtyFourBitsAreRefused) {
  for (uint64_t count : {(uint64_t(1) << 32) + 3, uint64_t(0x1555555555555556ull)}) {
    GltfBuilder b = fullScene();
    b.doc["accessors"][0]["count"] = count;
    const auto file = b.write(testFolder(), "wrap", Packing::Glb);
    expectMessage(inputErrorWithin(kLoaderHeadroomBytes, [&] { loadGltfScene(file); }),
                  {"wrap.glb: /accessors/0: out of range: " + std::to_string(count) + " elements"});
  }
}

// Many instances of one mesh, each small, together past the loader's triangle limit (and past
// 32-bit vertex numbers): refused at the instance that passes it, before the arrays grow.
TEST(GltfLimits, InstancesTogetherPastTheLimitAreRefusedNamingTheInstance) {
  GltfBuilder b;
  std::vector<float> positions;
  std::vector<uint32_t> indices;
  for (uint32_t i = 0; i < 100'000; ++i) {  // a strip of 100k triangles
    positions.insert(positions.end(), {float(i), 0, 0, float(i), 1, 0});
  }
  for (uint32_t i = 0; i + 2 < 200'000; i += 2) indices.insert(indices.end(), {i, i + 2, i + 1});
  const int mesh = b.addMesh({{"POSITION", b.addVec3(positions)}}, b.addIndices(indices));
  json children = json::array();
  for (int i = 0; i < 3000; ++i) {
    children.push_back(i + 1);
  }
  b.addNode({{"children", children}});
  for (int i = 0; i < 3000; ++i) b.addNode({{"mesh", mesh}, {"translation", {0, 0, i}}}, false);
  const auto file = b.write(testFolder(), "instances", Packing::Glb);
  expectMessage(inputErrorWithin(kLoaderHeadroomBytes, [&] { loadGltfScene(file); }),
                {"instances.glb: /nodes/", " -> /meshes/0/primitives/0: brings the scene to ", "beyond the loader's limit"});
}

// A buffer whose byteLength is far larger than its file (a terabyte over 60 bytes).
TEST(GltfLimits, ABufferLargerThanItsFileIsRefusedBeforeReadingIt) {
  GltfBuilder b = fullScene();
  const auto folder = testFolder();
  const auto file = b.write(folder, "tera", Packing::External);
  json d = json::parse(std::ifstream(file));
  d["buffers"][0]["byteLength"] = 1'000'000'000'000ull;
  writeText(file, d.dump());
  expectMessage(inputErrorWithin(kLoaderHeadroomBytes, [&] { loadGltfScene(file); }),
                {"tera.gltf: /buffers/0: short buffer", "1000000000000"});
}

}  // namespace
}  // namespace twopass::gltf_test
