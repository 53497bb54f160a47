// The real kitchen (/work/shared/scenes, never copied): skipped when absent.
#include <chrono>
#include <ctime>
#include <iostream>

#include "tests/gltf/gltf_test_util.h"

namespace twopass::gltf_test {
namespace {

const std::filesystem::path kKitchen = std::filesystem::path(TWOPASS_SOURCE_DIR) / "../shared/scenes/country-kitchen/kitchen.glb";

TEST(GltfKitchen, LoadsWithExpectedContent) {
  if (!std::filesystem::exists(kKitchen)) GTEST_SKIP() << "kitchen.glb not present";
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpuStart = std::clock();
  const SceneDescription s = loadGltfScene(kKitchen);
  const double cpuSeconds = double(std::clock() - cpuStart) / CLOCKS_PER_SEC;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << "kitchen: " << s.geometry.triangleCount() << " triangles, " << s.geometry.positions.size()
            << " vertices, " << s.materials.size() << " materials, " << s.textures.size() << " textures, "
            << s.degenerateTrianglesSkipped << " degenerate skipped, loaded in " << seconds << " s (" << cpuSeconds << " s CPU)\n";
  for (const auto& w : s.warnings) std::cout << "  warning: " << w << "\n";
  for (const auto& t : s.textures) std::cout << "  texture " << t.name << " " << t.width << "x" << t.height << "\n";

  EXPECT_EQ(s.geometry.triangleCount() + s.degenerateTrianglesSkipped, 1021596u);
  ASSERT_EQ(s.cameras.size(), 1u);
  EXPECT_EQ(s.cameras[0].name, "camera");
  EXPECT_NEAR(s.cameras[0].position.x, 1.211f, 1e-3f);
  EXPECT_NEAR(s.cameras[0].position.y, 1.805f, 1e-3f);
  EXPECT_NEAR(s.cameras[0].position.z, 3.852f, 1e-3f);
  EXPECT_NEAR(s.cameras[0].yfov * 180.0f / kPi, 36.517f, 1e-2f);
  EXPECT_EQ(s.materials.size(), 84u);
  int emissive = 0;
  for (const Material& m : s.materials) {
    if (!m.isEmissive()) continue;
    ++emissive;
    EXPECT_EQ(m.name, "WindowPane_Daylight");
    EXPECT_NEAR(m.emission.x, 13.5f, 1e-4f);
    EXPECT_NEAR(m.emission.y, 14.25f, 1e-4f);
    EXPECT_NEAR(m.emission.z, 15.0f, 1e-4f);
    EXPECT_FALSE(m.doubleSided);
  }
  EXPECT_EQ(emissive, 1);
  int glass = 0, mirrors = 0;
  for (const Material& m : s.materials) {
    glass += m.kind == MaterialKind::Dielectric;
    mirrors += m.kind == MaterialKind::Mirror;
  }
  EXPECT_EQ(glass, 5);    // wine glasses, microwave glass and digits, cooker glass, radio glass
  EXPECT_EQ(mirrors, 4);  // metallic 1 (default) with roughness 0
  EXPECT_EQ(s.textures.size(), 11u);
  EXPECT_TRUE(s.lights.empty());
  // Only the expected warnings: rough metals (19 metallic materials minus the 4 mirrors).
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_NE(s.warnings[0].find("rough metals"), std::string::npos);
}

}  // namespace
}  // namespace twopass::gltf_test
