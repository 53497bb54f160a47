// Orchestration: read and pre-check the file, let tinygltf parse it (with our file-system
// and image callbacks), then convert materials (with their media), geometry, cameras, lights
// and the scene's medium, and check the meshes that bound media.
#include "scene/gltf/gltf_loader.h"

#include <new>

#include "scene/gltf/gltf_common.h"
#include "scene/gltf/gltf_files.h"
#include "scene/gltf/gltf_geometry.h"
#include "scene/gltf/gltf_images.h"
#include "scene/gltf/gltf_materials.h"
#include "scene/gltf/gltf_media.h"
#include "scene/gltf/gltf_source.h"
#include "scene/gltf/gltf_validate.h"

namespace twopass {
namespace {

using namespace gltf_detail;

tinygltf::Model parseWithTinyGltf(const LoadContext& ctx, const GltfSource& src, FileAccessGuard& guard) {
  tinygltf::TinyGLTF loader;
  loader.SetFsCallbacks(guard.callbacks());
  loader.SetImageLoader(&keepEncodedImage, nullptr);
  tinygltf::Model model;
  std::string err, warn;
  bool ok = false;
  try {
    // base_dir "" so that the file callbacks see each URI itself and resolve it themselves.
    if (src.binary)
      ok = loader.LoadBinaryFromMemory(&model, &err, &warn, src.bytes.data(), unsigned(src.glbLength), "");
    else
      ok = loader.LoadASCIIFromString(&model, &err, &warn, reinterpret_cast<const char*>(src.bytes.data()),
                                      unsigned(src.jsonLength), "");
  } catch (const std::bad_alloc&) {
    throw SystemError(ctx.file.string() + ": out of memory while parsing");
  } catch (const std::exception& e) {
    ctx.fail("", std::string("invalid glTF: ") + e.what());
  }
  if (!ok) {
    while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
    ctx.fail("", "invalid glTF (tinygltf: " + err + ")");
  }
  return model;
}

}  // namespace

SceneDescription loadGltfScene(const std::filesystem::path& file, const GltfLoadOptions& options) {
  LoadContext ctx;
  ctx.file = file;
  ctx.options = options;
  std::error_code ec;
  ctx.folder = std::filesystem::weakly_canonical(std::filesystem::absolute(file, ec).parent_path(), ec);
  if (ec) ctx.fail("", "cannot resolve the file's folder: " + ec.message());

  GltfSource src = readGltfSource(ctx);
  FileAccessGuard guard(ctx);
  validateDocument(ctx, src, guard);
  collectUnsupportedFeatures(ctx, src.json);
  const tinygltf::Model model = parseWithTinyGltf(ctx, src, guard);
  std::vector<unsigned char>().swap(src.bytes);  // tinygltf holds its own copy of the buffers

  SceneDescription scene;
  scene.sourceFile = file;
  convertMaterials(ctx, model, src.json, scene);
  buildGeometry(ctx, model, src.json, scene);
  if (scene.geometry.triangleCount() == 0)
    ctx.fail("", "the scene has no triangles" + std::string(scene.degenerateTrianglesSkipped > 0
                                                               ? " (all " + std::to_string(scene.degenerateTrianglesSkipped) +
                                                                     " are degenerate)"
                                                               : ""));
  convertSceneMedium(ctx, model, src.json, scene);
  checkMediumVolumes(ctx, model, scene);
  if (scene.cameras.empty()) {
    scene.cameras.push_back(autoCamera(scene.bounds()));
    ctx.warnings.add("no perspective camera in the file: added camera \"auto\" framing the scene bounds", "");
  }
  scene.warnings = ctx.warnings.lines();
  return scene;
}

const Camera& selectCamera(const SceneDescription& scene, const std::string& nameOrIndex) {
  auto fail = [&](const std::string& why) -> const Camera& {
    std::string names;
    for (size_t i = 0; i < scene.cameras.size(); ++i)
      names += (i ? ", " : "") + std::string("\"") + scene.cameras[i].name + "\" (" + std::to_string(i) + ")";
    throw InputError(scene.sourceFile.string() + ": " + why + "; available cameras: " +
                     (names.empty() ? std::string("none") : names));
  };
  if (scene.cameras.empty()) return fail("the scene has no camera");
  if (nameOrIndex.empty()) return scene.cameras.front();
  for (const Camera& c : scene.cameras)
    if (c.name == nameOrIndex) return c;
  const bool digits = nameOrIndex.size() <= 9 && nameOrIndex.find_first_not_of("0123456789") == std::string::npos;
  if (digits) {
    const size_t index = std::stoul(nameOrIndex);
    if (index < scene.cameras.size()) return scene.cameras[index];
    return fail("camera index " + nameOrIndex + " is out of range");
  }
  return fail("no camera named \"" + nameOrIndex + "\"");
}

}  // namespace twopass
