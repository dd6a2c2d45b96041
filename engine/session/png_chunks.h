// The chunk structure of a PNG (ISO/IEC 15948, 5.3: after the 8-byte signature, chunks of a
// 4-byte big-endian length, a 4-byte type, the data and a CRC-32 of type and data), walked and
// checked in one place for the probe (image_io.cc) and the grey decoder (image_codecs.cc).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>

#include <zlib.h>

namespace perch::png {

inline constexpr std::size_t kSignatureBytes = 8;
inline constexpr std::size_t kChunkOverheadBytes = 12;  // length, type, CRC

inline uint32_t BigEndian32(const unsigned char* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | p[3];
}

// zlib's CRC-32, PNG's own (ISO 3309): a table a byte at a time was nearly half of a replay's
// start, as loading a session checks every image. In pieces, as zlib takes lengths as uInt.
inline uint32_t Crc32(const unsigned char* data, std::size_t n) {
  uLong crc = crc32(0L, Z_NULL, 0);
  while (n > 0) {
    const uInt piece = static_cast<uInt>(std::min<std::size_t>(n, 1u << 30));
    crc = crc32(crc, data, piece);
    data += piece;
    n -= piece;
  }
  return static_cast<uint32_t>(crc);
}

struct Chunk {
  std::string type;  // four letters
  const unsigned char* data = nullptr;
  uint32_t length = 0;
};

enum class WalkEnd {
  kStopped,    // the visitor returned false
  kOutOfData,  // fewer bytes left than a chunk's frame
  kTruncated,  // a chunk's length runs past the end
  kCorrupt,    // a chunk's CRC does not match (*corrupt_type: its type)
};

// Calls visit(const Chunk&) for each chunk after the signature, its length and CRC checked
// first, until visit returns false or a chunk fails its checks.
template <typename Visit>
WalkEnd WalkChunks(const std::string& bytes, Visit visit, std::string* corrupt_type = nullptr) {
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data());
  for (std::size_t at = kSignatureBytes; at + kChunkOverheadBytes <= bytes.size();) {
    const uint32_t length = BigEndian32(p + at);
    if (length > bytes.size() - at - kChunkOverheadBytes) return WalkEnd::kTruncated;
    Chunk chunk{std::string(bytes.data() + at + 4, 4), p + at + 8, length};
    if (Crc32(p + at + 4, std::size_t{length} + 4) != BigEndian32(p + at + 8 + length)) {
      if (corrupt_type) *corrupt_type = chunk.type;
      return WalkEnd::kCorrupt;
    }
    at += kChunkOverheadBytes + length;
    if (!visit(chunk)) return WalkEnd::kStopped;
  }
  return WalkEnd::kOutOfData;
}

}  // namespace perch::png
