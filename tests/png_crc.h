// The CRC-32 of PNG chunks (ISO 3309, as zlib's crc32), for tests that write PNG bytes by hand.
#pragma once

#include <cstddef>
#include <cstdint>

namespace twopass::test {

inline uint32_t pngCrc32(const uint8_t* data, size_t n) {
  uint32_t c = 0xFFFFFFFFu;
  for (size_t i = 0; i < n; ++i) {
    c ^= data[i];
    for (int k = 0; k < 8; ++k) c = c & 1 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
  }
  return ~c;
}

}  // namespace twopass::test
