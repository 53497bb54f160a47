// `twopass info SCENE`: what the loader made of a file, and everything it did not support.
// `twopass info SOLUTION`: the settings a pass-1 solution was computed with and how it ended.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "core/error.h"
#include "pass1_solution/solution_file.h"
#include "render/render_frames.h"
#include "scene/gltf/gltf_loader.h"

namespace twopass::cli {
namespace {

const char* kindName(MaterialKind kind) {
  switch (kind) {
    case MaterialKind::Diffuse: return "diffuse";
    case MaterialKind::Mirror: return "mirror";
    case MaterialKind::Dielectric: return "glass";
  }
  return "?";
}

const char* lightKindName(PunctualKind kind) {
  switch (kind) {
    case PunctualKind::Point: return "point";
    case PunctualKind::Spot: return "spot";
    case PunctualKind::Directional: return "directional";
  }
  return "?";
}

std::string formatVec(Vec3 v) {
  char text[96];
  std::snprintf(text, sizeof text, "(%.4g, %.4g, %.4g)", v.x, v.y, v.z);
  return text;
}

struct EmitterSummary {
  size_t triangles = 0;
  double area = 0;
  Rgb power{0.0f};  // W per channel
};

EmitterSummary summarizeEmitters(const SceneDescription& scene) {
  EmitterSummary summary;
  const TriangleGeometry& g = scene.geometry;
  for (size_t t = 0; t < g.triangleCount(); ++t) {
    const Material& m = scene.materials[g.materialIds[t]];
    if (!m.isEmissive()) continue;
    const Vec3 p0 = g.positions[g.indices[3 * t]];
    const Vec3 p1 = g.positions[g.indices[3 * t + 1]];
    const Vec3 p2 = g.positions[g.indices[3 * t + 2]];
    const double area = 0.5 * length(cross(p1 - p0, p2 - p0));
    ++summary.triangles;
    summary.area += area;
    summary.power += m.emission * float(kPi * area * (m.doubleSided ? 2.0 : 1.0));
  }
  return summary;
}

// Each medium: coefficients, albedo, mean free path and the optical depth across its extent
// (the diagonal of the bounding box of its material's triangles, or of the scene).
void describeMedia(const SceneDescription& scene, std::ostream& out) {
  out << "media: " << scene.media.size() << (scene.media.empty() ? "" : " (rendered by --method path and firstpass, computed by pass 1; final and guided treat them as vacuum)") << "\n";
  std::vector<Bounds3> extent(scene.media.size());
  std::vector<std::string> owner(scene.media.size());
  for (size_t i = 0; i < scene.materials.size(); ++i)
    if (const uint32_t m = scene.materials[i].interiorMedium; m < scene.media.size())
      owner[m] = scene.materials[i].name;
  const TriangleGeometry& g = scene.geometry;
  for (size_t t = 0; t < g.triangleCount(); ++t) {
    const uint32_t m = scene.materials[g.materialIds[t]].interiorMedium;
    if (m < scene.media.size())
      for (int k = 0; k < 3; ++k) extent[m].extend(g.positions[g.indices[3 * t + size_t(k)]]);
  }
  if (scene.sceneMedium < scene.media.size()) extent[scene.sceneMedium] = scene.bounds();
  for (size_t i = 0; i < scene.media.size(); ++i) {
    const HomogeneousMedium& m = scene.media[i];
    const Rgb sigmaT = m.sigmaT();
    const Rgb albedo = m.albedo();
    Rgb meanFreePath;
    for (int c = 0; c < 3; ++c) meanFreePath[c] = sigmaT[c] > 0 ? 1.0f / sigmaT[c] : kInfinity;
    out << "  [" << i << "] " << m.name << ": "
        << (i == scene.sceneMedium ? "fills the scene" : "inside material '" + owner[i] + "'") << "\n";
    out << "      sigma_a " << formatVec(m.sigmaA) << " 1/m, sigma_s " << formatVec(m.sigmaS) << " 1/m, g " << m.g
        << "\n      albedo " << formatVec(albedo) << ", mean free path " << formatVec(meanFreePath) << " m\n";
    if (extent[i].empty()) {
      out << "      no triangles use it\n";
      continue;
    }
    const float length = twopass::length(extent[i].diagonal());
    out << "      optical depth " << formatVec(sigmaT * length) << " across " << length << " m (the diagonal of the "
        << (i == scene.sceneMedium ? "scene's" : "material's triangles'") << " bounding box)\n";
  }
}

// The shortest text that reads back as the same number (0.0005, not 0.000500000024).
template <typename Number>
std::string exact(Number value) {
  char text[64];
  const auto end = std::to_chars(text, text + sizeof text, value).ptr;
  return std::string(text, end);
}

const char* yesNo(bool value) { return value ? "yes" : "no"; }

// One "name: value" line per setting, so that scripts and tests can read them back.
int describeSolution(const std::filesystem::path& file, std::ostream& out) {
  const SolutionSummary summary = readSolutionSummary(file);
  const Pass1Settings& s = summary.settings;
  const Pass1Statistics& t = summary.statistics;
  out << "pass-1 solution: " << file.string() << " (version " << summary.version << ")\n";
  out << "scene hash: " << hashText(summary.sceneHash) << "\n";
  out << "settings:\n";
  out << "  particles: " << s.particles << (s.particles ? "" : " (no particle budget)") << "\n";
  out << "  time budget: " << exact(s.timeBudgetSeconds) << " s\n";
  out << "  incremental time budget: " << exact(s.incrementalTimeBudgetSeconds) << " s\n";
  out << "  convergence: " << exact(s.convergence) << "\n";
  out << "  eps: " << exact(s.eps) << "\n";
  out << "  min area fraction: " << exact(s.minAreaFraction) << "\n";
  out << "  seed: " << s.seed << "\n";
  out << "  particles per iteration: " << s.particlesPerIteration << (s.particlesPerIteration ? "" : " (automatic)")
      << "\n";
  out << "  incremental particle share: " << exact(s.incrementalParticleShare) << "\n";
  out << "  timed particles per iteration: " << s.timedParticlesPerIteration << "\n";
  out << "  timed iterations cover patches: " << yesNo(s.timedIterationsCoverPatches) << "\n";
  out << "  incremental unshot fraction: " << exact(s.incrementalUnshotFraction) << "\n";
  out << "  max iterations: " << s.maxIterations << "\n";
  out << "  max specular depth: " << s.maxSpecularDepth << "\n";
  out << "  clusters: " << yesNo(s.useClusters) << "\n";
  out << "  max links per element: " << s.maxLinksPerElement << "\n";
  out << "  memory limit bytes: " << s.memoryLimitBytes << "\n";
  out << "outcome:\n";
  out << "  iterations: " << t.iterations << "\n";
  out << "  incremental iterations: " << t.incrementalIterations << "\n";
  out << "  particles shot: " << t.particles << "\n";
  out << "  seconds: " << exact(t.seconds) << "\n";
  out << "  emitted power: " << exact(t.emittedPower) << " W\n";
  out << "  unshot fraction: " << exact(t.unshotFraction) << "\n";
  out << "  relative standard error: " << exact(t.relativeStandardError) << "\n";
  out << "  links merged into parents: " << t.linksMergedIntoParents << "\n";
  out << "  incremental iterations left: " << t.incrementalIterationsLeft << "\n";
  out << "  absorbed in media: " << exact(t.absorbedInMediaPower) << " W\n";
  out << "  volume elements: " << summary.volumeElements << " (" << summary.volumeLeaves << " leaves)\n";
  return kExitOk;
}

}  // namespace

int runInfo(const InfoOptions& options) {
  if (looksLikeSolutionFile(options.scene)) return describeSolution(options.scene, std::cout);
  GltfLoadOptions loadOptions;
  loadOptions.allowExternalFiles = options.allowExternalFiles;
  const SceneDescription scene = loadGltfScene(options.scene, loadOptions);
  std::ostream& out = std::cout;
  out << "scene: " << options.scene.string() << "\n";
  out << "triangles: " << scene.geometry.triangleCount();
  if (scene.degenerateTrianglesSkipped) out << " (" << scene.degenerateTrianglesSkipped << " degenerate skipped)";
  out << "\nobjects: " << scene.objects.size() << "\n";

  size_t kindCounts[3] = {0, 0, 0};
  for (const Material& m : scene.materials) ++kindCounts[int(m.kind)];
  out << "materials: " << scene.materials.size() << " (diffuse " << kindCounts[0] << ", mirror " << kindCounts[1]
      << ", glass " << kindCounts[2] << ")\n";
  for (size_t i = 0; i < scene.materials.size(); ++i) {
    const Material& m = scene.materials[i];
    out << "  [" << i << "] " << (m.name.empty() ? "(unnamed)" : m.name) << ": " << kindName(m.kind) << " "
        << formatVec(m.baseColor);
    if (m.baseColorTexture >= 0) out << " x texture " << m.baseColorTexture;
    if (m.kind == MaterialKind::Dielectric) out << " ior " << m.ior;
    if (m.isEmissive()) out << ", emits " << formatVec(m.emission) << " W/(m^2 sr)" << (m.doubleSided ? " both sides" : "");
    out << "\n";
  }
  describeMedia(scene, out);
  out << "textures: " << scene.textures.size() << "\n";
  for (const Texture& t : scene.textures) out << "  " << t.name << " " << t.width << "x" << t.height << "\n";

  const EmitterSummary emitters = summarizeEmitters(scene);
  out << "lights: " << emitters.triangles << " emissive triangles (" << emitters.area << " m^2, power "
      << formatVec(emitters.power) << " W), " << scene.lights.size() << " punctual\n";
  for (const PunctualLight& l : scene.lights) {
    out << "  " << lightKindName(l.kind) << " '" << l.name << "' ";
    if (l.kind != PunctualKind::Directional) out << "at " << formatVec(l.position) << " ";
    if (l.kind != PunctualKind::Point) out << "towards " << formatVec(l.direction) << " ";
    out << formatVec(l.intensity) << (l.kind == PunctualKind::Directional ? " W/m^2" : " W/sr");
    if (l.kind == PunctualKind::Spot)
      out << ", cone " << l.innerConeAngle * 180 / kPi << ".." << l.outerConeAngle * 180 / kPi << " deg";
    out << "\n";
  }
  out << "cameras: " << scene.cameras.size() << "\n";
  for (size_t i = 0; i < scene.cameras.size(); ++i) {
    const Camera& c = scene.cameras[i];
    out << "  [" << i << "] " << c.name << " at " << formatVec(c.position) << " looking " << formatVec(c.forward)
        << ", vertical fov " << c.yfov * 180 / kPi << " deg";
    if (c.aspectRatio > 0) out << ", aspect " << c.aspectRatio;
    if (i < scene.cameraPaths.size() && scene.cameraPaths[i].animated())
      out << ", animated (keys from " << scene.cameraPaths[i].firstKeySeconds << " to "
          << scene.cameraPaths[i].lastKeySeconds << " s; at rest as shown)";
    out << "\n";
  }
  const Bounds3 bounds = scene.bounds();
  out << "bounds: " << formatVec(bounds.lower) << " .. " << formatVec(bounds.upper) << "\n";
  out << "warnings: " << scene.warnings.size() << "\n";
  for (const std::string& w : scene.warnings) out << "  " << w << "\n";
  return kExitOk;
}

}  // namespace twopass::cli
