// libFuzzer harness: the image reader behind `twopass compare` (readImage: EXR or PNG through
// OpenImageIO), from memory (readImageFromMemory: OIIO's IOProxy, no file). The format is
// chosen by the input's magic bytes as OIIO would by the file's; the image is then compared
// with itself, as compare would. Bad input must end in InputError (or SystemError); anything else (another
// exception, a crash, a sanitizer finding, a leak, a hang, over 2 GB) is a finding.
#include <OpenImageIO/imageio.h>

#include <cstdint>
#include <cstring>

#include "core/error.h"
#include "image/image_compare.h"
#include "image/image_output.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // One thread: OIIO's pool would make runs differ and leak-check its workers.
  OIIO::attribute("threads", 1);
  OIIO::attribute("exr_threads", 1);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const bool png = size >= 4 && std::memcmp(data, "\x89PNG", 4) == 0;
  try {
    const twopass::RenderedImage image = twopass::readImageFromMemory(data, size, png ? "fuzz.png" : "fuzz.exr");
    const twopass::ImageComparison comparison = twopass::compareImages(image, image);
    (void)comparison;
  } catch (const twopass::InputError&) {
  } catch (const twopass::SystemError&) {  // OIIO failing to compare: exit 2 in compare, not a crash
  }
  return 0;
}
