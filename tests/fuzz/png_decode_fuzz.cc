// libFuzzer target for the PNG decoder (engine/session/image_codecs.h): arbitrary bytes behind a
// PNG signature, each chunk's CRC made right first (else almost every mutation stops at the CRC
// check and the chunk parsers are never reached). The 8-bit grey path of its own and libpng's
// path for the rest must never crash, read out of bounds (AddressSanitizer) or overflow
// (UndefinedBehaviorSanitizer); a decoded image must have pixels.
#include <cstddef>
#include <cstdint>
#include <string>

#include <zlib.h>

#include "engine/session/image_codecs.h"

namespace {

uint32_t BigEndian32(const std::string& b, std::size_t at) {
  return uint32_t{static_cast<uint8_t>(b[at])} << 24 | uint32_t{static_cast<uint8_t>(b[at + 1])} << 16 |
         uint32_t{static_cast<uint8_t>(b[at + 2])} << 8 | static_cast<uint8_t>(b[at + 3]);
}

// Rewrites the CRC of every whole chunk, up to the first whose length runs past the end.
void FixChunkCrcs(std::string* png) {
  for (std::size_t at = 8; at + 12 <= png->size();) {
    const uint32_t length = BigEndian32(*png, at);
    if (length > png->size() - at - 12) return;
    const uLong crc = crc32(0L, reinterpret_cast<const Bytef*>(png->data()) + at + 4, length + 4);
    for (int i = 0; i < 4; ++i) (*png)[at + 8 + length + i] = static_cast<char>(crc >> (24 - 8 * i));
    at += 12 + length;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  std::string png(reinterpret_cast<const char*>(data), size);
  if (png.size() < 8) return 0;
  png.replace(0, 8, "\x89PNG\r\n\x1a\n", 8);
  FixChunkCrcs(&png);
  for (bool grey : {true, false}) {
    cv::Mat image;
    if (perch::DecodePngBytes("fuzz.png", png, grey, &image).ok() && image.empty()) __builtin_trap();
  }
  return 0;
}
