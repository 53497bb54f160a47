// libFuzzer harness: the glTF loader (loadGltfScene) on a .gltf or .glb and the files beside
// it (fuzz_input.h), written to a folder in /dev/shm (memory) that is emptied each run.
// Bad input must end in InputError; SystemError (an unreadable file) is allowed too. Any
// other exception, a crash, a sanitizer finding, a leak or a hang is a finding.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.h"
#include "fuzz_input.h"
#include "scene/gltf/gltf_loader.h"

namespace {

namespace fs = std::filesystem;

const fs::path& folder() {
  static const fs::path dir = [] {
    const fs::path base = fs::exists("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
    fs::path d = base / ("twopass-fuzz-gltf-" + std::to_string(getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

void write(const fs::path& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const fs::path& dir = folder();
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) fs::remove_all(entry.path(), ec);
  const auto files = twopass::fuzz::splitFuzzInput(data, size);
  const bool glb = files[0].bytes.substr(0, 4) == "glTF";
  const fs::path scene = dir / (glb ? "scene.glb" : "scene.gltf");
  write(scene, files[0].bytes);
  for (size_t i = 1; i < files.size(); ++i)
    if (files[i].name != scene.filename()) write(dir / files[i].name, files[i].bytes);
  try {
    const twopass::SceneDescription description = twopass::loadGltfScene(scene);
    (void)description;
  } catch (const twopass::InputError&) {
  } catch (const twopass::SystemError&) {
  }
  return 0;
}
