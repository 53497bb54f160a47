// Bad input: each case throws one InputError naming the file and the place (JSON pointer or
// line:column); the file-access policy; and no crash whatever the bytes.
#include <cmath>
#include <limits>

#include "tests/gltf/gltf_test_util.h"
#include "tests/png_crc.h"

namespace twopass::gltf_test {
namespace {

void expectMessage(const std::string& msg, std::initializer_list<const char*> parts) {
  for (const char* p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' missing in: " << msg;
}

GltfBuilder triangleScene() {
  GltfBuilder b;
  b.addNode({{"mesh", b.addTriangleMesh()}});
  return b;
}

TEST(GltfErrors, MalformedJsonHasLineAndColumn) {
  const auto folder = testFolder();
  writeText(folder / "broken.gltf", "{\n  \"asset\": {\"version\": \"2.0\"},\n  \"nodes\": [ {\"name\": \"a\",} ]\n}\n");
  expectMessage(inputErrorOf([&] { loadGltfScene(folder / "broken.gltf"); }), {"broken.gltf:3:27:", "malformed JSON"});
  writeText(folder / "cut.gltf", "{\n  \"asset\": {\"version\": \"2.0\"");
  expectMessage(inputErrorOf([&] { loadGltfScene(folder / "cut.gltf"); }), {"cut.gltf:2:29:", "malformed JSON"});
  writeText(folder / "overflow.gltf", "{\"asset\": {\"version\": \"2.0\"},\n \"extras\": [1e999]}");
  expectMessage(inputErrorOf([&] { loadGltfScene(folder / "overflow.gltf"); }), {"overflow.gltf:2:13:", "1e999"});
  // In a GLB the position is within the JSON chunk.
  GltfBuilder b = triangleScene();
  auto bytes = b.glbBytes(b.doc);
  const std::string text(bytes.begin() + 20, bytes.begin() + 40);
  const size_t colon = text.find(':');  // first ':' of {"asset":...
  bytes[20 + colon] = '=';
  writeBytes(folder / "broken.glb", bytes);
  expectMessage(inputErrorOf([&] { loadGltfScene(folder / "broken.glb"); }),
                {("broken.glb:1:" + std::to_string(colon + 1) + ":").c_str(), "JSON chunk"});
}

TEST(GltfErrors, ExcessiveNestingIsRefusedWithPosition) {
  const auto folder = testFolder();
  std::string deep = "{\"asset\":{\"version\":\"2.0\"},\n\"extras\":" + std::string(1000, '[') + std::string(1000, ']') + "}";
  writeText(folder / "deep.gltf", deep);
  expectMessage(inputErrorOf([&] { loadGltfScene(folder / "deep.gltf"); }), {"deep.gltf:2:", "nested deeper"});
}

TEST(GltfErrors, MissingAndShortBuffers) {
  const auto folder = testFolder();
  GltfBuilder b = triangleScene();
  auto file = b.write(folder, "ext", Packing::External);
  std::filesystem::remove(folder / "ext.bin");
  expectMessage(inputErrorOf([&] { loadGltfScene(file); }), {"ext.gltf", "/buffers/0/uri", "file not found"});
  std::vector<uint8_t> shortBin(b.bin.begin(), b.bin.end() - 8);
  writeBytes(folder / "ext.bin", shortBin);
  expectMessage(inputErrorOf([&] { loadGltfScene(file); }), {"ext.gltf", "/buffers/0", "short buffer"});

  // A data: URI holding fewer bytes than byteLength.
  json d = b.doc;
  std::vector<uint8_t> cut(b.bin.begin(), b.bin.end() - 6);
  d["buffers"] = json::array({json{{"byteLength", b.bin.size()}, {"uri", "data:application/octet-stream;base64," + base64(cut)}}});
  writeText(folder / "emb.gltf", d.dump());
  expectMessage(inputErrorOf([&] { loadGltfScene(folder / "emb.gltf"); }), {"emb.gltf", "/buffers/0", "short buffer"});

  // A GLB whose buffer claims more than the BIN chunk holds.
  GltfBuilder g = triangleScene();
  json gd = g.doc;
  auto bytes = g.glbBytes(gd);
  const std::string from = "\"byteLength\":" + std::to_string(g.bin.size()) + "}]";
  std::string text(bytes.begin() + 20, bytes.begin() + 20 + (bytes[12] | bytes[13] << 8));
  const size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, from.size(), "\"byteLength\":" + std::to_string(g.bin.size() + 4) + "}]");
  while (text.size() % 4) text.pop_back();  // the replacement is longer by one or two digits at most
  ASSERT_EQ(text.back(), ' ');
  std::copy(text.begin(), text.end(), bytes.begin() + 20);
  writeBytes(folder / "short.glb", bytes);
  expectMessage(inputErrorOf([&] { loadGltfScene(folder / "short.glb"); }), {"short.glb", "/buffers/0", "short buffer"});
}

TEST(GltfErrors, AccessorAndIndexOutOfRange) {
  const auto folder = testFolder();
  GltfBuilder b = triangleScene();
  b.doc["accessors"][0]["count"] = 100;  // POSITION claims 100 vertices in a 36-byte view
  expectMessage(inputErrorOf([&] { loadGltfScene(b.write(folder, "a", Packing::Glb)); }), {"a.glb", "/accessors/0", "out of range"});

  b = triangleScene();
  b.doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 42;
  expectMessage(inputErrorOf([&] { loadGltfScene(b.write(folder, "b", Packing::Glb)); }),
                {"b.glb", "/meshes/0/primitives/0/attributes/POSITION", "42 is not an index into /accessors"});

  b = triangleScene();
  const uint16_t bad[3] = {0, 1, 7};
  std::memcpy(&b.bin[b.doc["bufferViews"][3]["byteOffset"].get<size_t>()], bad, sizeof bad);
  expectMessage(inputErrorOf([&] { loadGltfScene(b.write(folder, "c", Packing::Glb)); }),
                {"c.glb", "/meshes/0/primitives/0", "index 7", "/accessors/3", "POSITION has 3 vertices"});

  b = triangleScene();
  b.doc["bufferViews"][1]["byteLength"] = 4096;
  expectMessage(inputErrorOf([&] { loadGltfScene(b.write(folder, "d", Packing::Glb)); }), {"d.glb", "/bufferViews/1", "outside /buffers/0"});

  b = triangleScene();
  b.doc["nodes"][0]["mesh"] = 3;
  expectMessage(inputErrorOf([&] { loadGltfScene(b.write(folder, "e", Packing::Glb)); }), {"e.glb", "/nodes/0/mesh"});

  b = triangleScene();
  b.doc["accessors"][1]["count"] = 2;  // NORMAL count differs from POSITION
  expectMessage(inputErrorOf([&] { loadGltfScene(b.write(folder, "f", Packing::Glb)); }),
                {"f.glb", "/meshes/0/primitives/0/attributes/NORMAL"});

  b = triangleScene();
  b.doc["accessors"][0]["componentType"] = 5123;  // POSITION as unsigned shorts
  expectMessage(inputErrorOf([&] { loadGltfScene(b.write(folder, "g", Packing::Glb)); }), {"g.glb", "/accessors/0", "VEC3 of FLOAT"});
}

TEST(GltfErrors, NonFinitePositions) {
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    GltfBuilder b = triangleScene();
    std::memcpy(&b.bin[4], &bad, 4);  // y of vertex 0 of accessor 0
    const std::string msg = inputErrorOf([&] { loadGltfScene(b.write(testFolder(), "nan", Packing::Glb)); });
    expectMessage(msg, {"nan.glb", "/accessors/0", "not finite"});
  }
}

TEST(GltfErrors, NodeCyclesAndSharedChildren) {
  const auto folder = testFolder();
  GltfBuilder b;
  const int mesh = b.addTriangleMesh();
  b.addNode({{"mesh", mesh}, {"children", {1}}});
  b.addNode({{"children", {0}}}, false);
  expectMessage(inputErrorOf([&] { loadGltfScene(b.write(folder, "cycle", Packing::Glb)); }), {"cycle.glb", "/nodes/0", "cycle"});
  GltfBuilder self;
  self.addNode({{"mesh", self.addTriangleMesh()}, {"children", {0}}});
  expectMessage(inputErrorOf([&] { loadGltfScene(self.write(folder, "self", Packing::Glb)); }), {"self.glb", "/nodes/0", "cycle"});
  GltfBuilder shared;
  const int m2 = shared.addTriangleMesh();
  shared.addNode({{"children", {2}}});
  shared.addNode({{"children", {2}}});
  shared.addNode({{"mesh", m2}}, false);
  expectMessage(inputErrorOf([&] { loadGltfScene(shared.write(folder, "shared", Packing::Glb)); }),
                {"shared.glb", "/nodes/2", "only one parent"});
}

TEST(GltfErrors, EmptyScenes) {
  const auto folder = testFolder();
  GltfBuilder none;
  none.addNode({{"name", "empty"}});
  expectMessage(inputErrorOf([&] { loadGltfScene(none.write(folder, "none", Packing::Embedded)); }), {"none.gltf", "no triangles"});
  GltfBuilder flat;
  flat.addNode({{"mesh", flat.addMesh({{"POSITION", flat.addVec3({0, 0, 0, 1, 1, 1, 2, 2, 2})}})}});
  expectMessage(inputErrorOf([&] { loadGltfScene(flat.write(folder, "flat", Packing::Glb)); }),
                {"flat.glb", "no triangles", "degenerate"});
}

TEST(GltfErrors, BrokenGlbContainers) {
  const auto folder = testFolder();
  GltfBuilder b = triangleScene();
  const auto good = b.glbBytes(b.doc);
  auto write = [&](const char* name, std::vector<uint8_t> bytes) {
    writeBytes(folder / name, bytes);
    return inputErrorOf([&] { loadGltfScene(folder / name); });
  };
  expectMessage(write("half.glb", std::vector<uint8_t>(good.begin(), good.begin() + long(good.size() / 2))), {"half.glb", "truncated"});
  auto big = good;
  const uint32_t huge = 0x7FFFFFF0;
  std::memcpy(&big[12], &huge, 4);  // JSON chunk longer than the file
  expectMessage(write("bigchunk.glb", big), {"bigchunk.glb", "JSON chunk length"});
  auto bigBin = good;
  const size_t binHeader = 20 + (good[12] | good[13] << 8);
  std::memcpy(&bigBin[binHeader], &huge, 4);
  expectMessage(write("bigbin.glb", bigBin), {"bigbin.glb", "BIN chunk length", "exceeds"});
  auto magic = good;
  magic[0] = 'x';
  expectMessage(write("magic.glb", magic), {"magic.glb", "magic"});
  auto version = good;
  version[4] = 1;
  expectMessage(write("v1.glb", version), {"v1.glb", "version 1"});
  expectMessage(write("tiny.glb", {'g', 'l', 'T', 'F', 2, 0}), {"tiny.glb", "truncated"});
  expectMessage(inputErrorOf([&] { loadGltfScene(folder / "absent.glb"); }), {"absent.glb", "file not found"});
}

TEST(GltfErrors, TinygltfSchemaErrorsNameTheFile) {
  GltfBuilder b = triangleScene();
  b.doc["accessors"][2].erase("count");
  expectMessage(inputErrorOf([&] { loadGltfScene(b.write(testFolder(), "nocount", Packing::Glb)); }), {"nocount.glb", "/accessors/2", "count"});
  // Errors only tinygltf detects still name the file.
  b = triangleScene();
  b.doc["animations"] = json::array({json{{"channels", json::array()}, {"samplers", json::array({json::object()})}}});
  expectMessage(inputErrorOf([&] { loadGltfScene(b.write(testFolder(), "noindex", Packing::Glb)); }),
                {"noindex.glb", "invalid glTF (tinygltf:"});
}

TEST(GltfFiles, UrisStayInsideTheSceneFolderUnlessAllowed) {
  const auto top = testFolder();
  const auto folder = top / "scene";
  std::filesystem::create_directories(folder / "sub");
  GltfBuilder b = triangleScene();
  writeBytes(top / "outside.bin", b.bin);
  writeBytes(folder / "sub" / "inside.bin", b.bin);
  auto withUri = [&](const std::string& name, const std::string& uri) {
    json d = b.doc;
    d["buffers"] = json::array({json{{"byteLength", b.bin.size()}, {"uri", uri}}});
    writeText(folder / name, d.dump());
    return folder / name;
  };
  expectMessage(inputErrorOf([&] { loadGltfScene(withUri("up.gltf", "../outside.bin")); }),
                {"up.gltf", "/buffers/0/uri", "outside the scene folder"});
  expectMessage(inputErrorOf([&] { loadGltfScene(withUri("sneaky.gltf", "sub/../../outside.bin")); }),
                {"sneaky.gltf", "/buffers/0/uri", "outside the scene folder"});
  expectMessage(inputErrorOf([&] { loadGltfScene(withUri("abs.gltf", (top / "outside.bin").string())); }),
                {"abs.gltf", "/buffers/0/uri", "absolute path"});
  std::filesystem::create_symlink(top / "outside.bin", folder / "link.bin");  // inside by name only
  expectMessage(inputErrorOf([&] { loadGltfScene(withUri("link.gltf", "link.bin")); }),
                {"link.gltf", "/buffers/0/uri", "outside the scene folder"});
  EXPECT_EQ(loadGltfScene(withUri("in.gltf", "sub/../sub/inside.bin")).geometry.triangleCount(), 1u);
  EXPECT_EQ(loadGltfScene(withUri("pct.gltf", "sub/%69nside.bin")).geometry.triangleCount(), 1u);  // %69 = 'i'
  GltfLoadOptions allow;
  allow.allowExternalFiles = true;
  EXPECT_EQ(loadGltfScene(folder / "up.gltf", allow).geometry.triangleCount(), 1u);
  EXPECT_EQ(loadGltfScene(folder / "abs.gltf", allow).geometry.triangleCount(), 1u);

  // Images follow the same policy; only base-colour images are ever needed.
  json d = b.doc;
  d["buffers"] = json::array({json{{"byteLength", b.bin.size()}, {"uri", "sub/inside.bin"}}});
  d["materials"] = json::array({json{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}});
  d["meshes"][0]["primitives"][0]["material"] = 0;
  d["textures"] = json::array({json{{"source", 0}}});
  writeBytes(top / "outside.png", {0x89, 'P', 'N', 'G'});
  auto withImage = [&](const std::string& name, const std::string& uri) {
    d["images"] = json::array({json{{"uri", uri}}});
    writeText(folder / name, d.dump());
    return inputErrorOf([&] { loadGltfScene(folder / name); });
  };
  expectMessage(withImage("img-up.gltf", "../outside.png"), {"img-up.gltf", "/images/0", "outside the scene folder"});
  expectMessage(withImage("img-missing.gltf", "nothere.png"), {"img-missing.gltf", "/images/0", "file not found"});
  writeBytes(folder / "garbage.png", {1, 2, 3, 4, 5, 6, 7, 8});
  expectMessage(withImage("img-bad.gltf", "garbage.png"), {"img-bad.gltf", "/images/0", "cannot decode"});
}

uint32_t crc32(const uint8_t* data, size_t n) { return test::pngCrc32(data, n); }

// A PNG header claiming 100000 x 100000 texels (30 GB as floats) must be refused before
// anything that size is allocated.
TEST(GltfErrors, HugeImageDimensionsAreRefused) {
  std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A, 0, 0, 0, 13};
  const size_t typeAt = png.size();
  auto be32 = [&](uint32_t v) {
    for (int i = 3; i >= 0; --i) png.push_back(uint8_t(v >> (8 * i)));
  };
  png.insert(png.end(), {'I', 'H', 'D', 'R'});
  be32(100000), be32(100000);
  png.insert(png.end(), {8, 2, 0, 0, 0});
  be32(crc32(&png[typeAt], png.size() - typeAt));
  be32(2);  // an IDAT chunk (reading the header stops at it)
  const size_t idat = png.size();
  png.insert(png.end(), {'I', 'D', 'A', 'T', 0x78, 0x9C});
  be32(crc32(&png[idat], 6));
  const size_t iend = png.size() + 4;
  be32(0);
  png.insert(png.end(), {'I', 'E', 'N', 'D'});
  be32(crc32(&png[iend], 4));
  GltfBuilder b;
  b.addNode({{"mesh", b.addTriangleMesh(b.addMaterial({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}))}});
  b.doc["images"] = json::array({json{{"bufferView", b.addView(png.data(), png.size())}, {"mimeType", "image/png"}}});
  b.doc["textures"] = json::array({json{{"source", 0}}});
  // In a child limited to 256 MB more than it has: a decoder that allocated first would fail.
  const auto file = b.write(testFolder(), "bomb", Packing::Glb);
  expectMessage(inputErrorWithin(kLoaderHeadroomBytes, [&] { loadGltfScene(file); }),
                {"bomb.glb", "/images/0", "100000 x 100000"});
}

// Every truncation and many single-byte corruptions of a valid GLB either load or throw
// InputError: no crash, no other exception.
TEST(GltfRobustness, TruncatedAndCorruptedGlbNeverCrash) {
  const auto folder = testFolder();
  GltfBuilder b;
  const int mat = b.addMaterial({{"pbrMetallicRoughness", {{"metallicFactor", 0}}}});
  b.addNode({{"mesh", b.addTriangleMesh(mat)}, {"children", {1}}});
  b.addNode({{"mesh", 0}, {"scale", {-1, 1, 1}}}, false);
  const auto good = b.glbBytes(b.doc);
  ASSERT_EQ(loadGltfScene(b.write(folder, "good", Packing::Glb)).geometry.triangleCount(), 2u);
  auto attempt = [&](const std::vector<uint8_t>& bytes) {
    writeBytes(folder / "x.glb", bytes);
    try {
      loadGltfScene(folder / "x.glb");
    } catch (const InputError&) {
    }
  };
  for (size_t n = 0; n < good.size(); n += 3) attempt(std::vector<uint8_t>(good.begin(), good.begin() + long(n)));
  uint32_t state = 12345;
  for (int trial = 0; trial < 300; ++trial) {
    auto bytes = good;
    state = state * 1664525u + 1013904223u;
    const size_t at = state % bytes.size();
    state = state * 1664525u + 1013904223u;
    bytes[at] = uint8_t(state >> 24);
    attempt(bytes);
  }
}

}  // namespace
}  // namespace twopass::gltf_test
