// libFuzzer harness: the pass-1 solution reader (readSolution) for a tiny scene
// (tests/fuzz/solution_scene.gltf, the CLI tests' tiny scene: the seeds stay small).
// An input starting with the file's magic "TWOPASS1" is read as a whole file (header checks);
// any other is a payload after the scene hash: the harness puts the scene's hash in
// front and the header (size, checksum) around it, so that mutations reach the parser of
// patches, elements, clusters and links instead of stopping at the checksum.
// Bad input must end in InputError; anything else is a finding.
#include <cstdint>
#include <cstring>
#include <vector>

#include "core/error.h"
#include "pass1_solution/pass1_solution.h"
#include "pass1_solution/solution_file.h"
#include "scene/gltf/gltf_loader.h"
#include "scene/render_scene.h"

namespace {

const twopass::RenderScene& scene() {
  static const twopass::RenderScene s(twopass::loadGltfScene(TWOPASS_SOURCE_DIR "/tests/fuzz/solution_scene.gltf"));
  return s;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const uint64_t hash = twopass::hashSceneForPass1(scene());
  std::vector<unsigned char> file;
  if (size >= 8 && std::memcmp(data, "TWOPASS1", 8) == 0) {
    file.assign(data, data + size);
  } else {
    std::vector<unsigned char> payload(sizeof hash + size);
    std::memcpy(payload.data(), &hash, sizeof hash);
    if (size) std::memcpy(payload.data() + sizeof hash, data, size);
    file = twopass::solutionFileAround(payload.data(), payload.size());
  }
  try {
    const twopass::Pass1Solution solution = twopass::readSolution(file, "fuzz.tp1", scene());
    (void)solution;
  } catch (const twopass::InputError&) {
  }
  return 0;
}
