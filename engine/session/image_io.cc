#include "engine/session/image_io.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include "engine/core/file_util.h"
#include "engine/session/image_codecs.h"
#include "engine/session/png_chunks.h"
#include "engine/session/session.h"

namespace perch {
namespace {

namespace fs = std::filesystem;

constexpr std::size_t kMaxImageFileBytes = std::size_t{1} << 30;  // 1 GiB

Status Bad(const std::string& path, const std::string& what) {
  return DataLoss(path + ": " + what);
}

Status ProbePng(const std::string& path, const std::string& bytes, ImageInfo* info) {
  bool seen_header = false, header_bad = false, seen_end = false;
  std::string corrupt;
  const png::WalkEnd end = png::WalkChunks(
      bytes,
      [&](const png::Chunk& chunk) {
        if (!seen_header) {
          if (chunk.type != "IHDR" || chunk.length != 13) {
            header_bad = true;
            return false;
          }
          info->width = static_cast<int>(png::BigEndian32(chunk.data));
          info->height = static_cast<int>(png::BigEndian32(chunk.data + 4));
          const int colour = chunk.data[9];
          info->channels = colour == 0 ? 1 : colour == 2 ? 3 : colour == 4 ? 2 : colour == 6 ? 4 : 1;
          seen_header = true;
        }
        seen_end = chunk.type == "IEND";
        return !seen_end;
      },
      &corrupt);
  if (end == png::WalkEnd::kTruncated) return Bad(path, "PNG truncated inside a chunk");
  if (end == png::WalkEnd::kCorrupt) return Bad(path, "PNG chunk " + corrupt + " is corrupt (CRC mismatch)");
  if (header_bad) return Bad(path, "PNG without an IHDR header chunk");
  if (!seen_header) return Bad(path, "PNG truncated before its header");
  if (!seen_end) return Bad(path, "PNG truncated (no IEND chunk)");
  info->format = "png";
  return Status::Ok();
}

Status ProbeJpeg(const std::string& path, const std::string& bytes, ImageInfo* info) {
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data());
  std::size_t pos = 2;
  bool have_size = false;
  while (pos + 4 <= bytes.size()) {
    if (p[pos] != 0xFF) return Bad(path, "JPEG marker expected at byte " + std::to_string(pos));
    const unsigned char marker = p[pos + 1];
    if (marker == 0xFF) { ++pos; continue; }  // fill byte
    if (marker == 0xD9) break;
    if (marker >= 0xD0 && marker <= 0xD7) { pos += 2; continue; }
    const std::size_t length = (std::size_t{p[pos + 2]} << 8) | p[pos + 3];
    if (length < 2 || pos + 2 + length > bytes.size()) return Bad(path, "JPEG truncated inside a segment");
    const bool sof = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (sof && length >= 8) {
      info->height = (p[pos + 5] << 8) | p[pos + 6];
      info->width = (p[pos + 7] << 8) | p[pos + 8];
      info->channels = p[pos + 9];
      have_size = true;
    }
    pos += 2 + length;
    if (marker == 0xDA) {
      // Entropy-coded data follows up to the next marker that is not a stuffed 0xFF00 or a restart:
      // the image is complete only if an end-of-image marker closes it.
      const unsigned char* end = p + bytes.size();
      const unsigned char* q = p + pos;
      while (q + 1 < end && !(q[0] == 0xFF && q[1] != 0x00 && !(q[1] >= 0xD0 && q[1] <= 0xD7))) ++q;
      if (q + 1 >= end) return Bad(path, "JPEG truncated (no end-of-image marker)");
      pos = static_cast<std::size_t>(q - p);
    }
  }
  if (pos + 2 > bytes.size() || p[pos] != 0xFF || p[pos + 1] != 0xD9) {
    return Bad(path, "JPEG truncated (no end-of-image marker)");
  }
  if (!have_size) return Bad(path, "JPEG without a frame header");
  info->format = "jpeg";
  return Status::Ok();
}

// PFM: "Pf" (grey) or "PF" (colour), width height, scale (negative: little endian), then rows
// bottom to top.
Status ParsePfmHeader(const std::string& path, const std::string& bytes, ImageInfo* info,
                      std::size_t* data_offset, bool* little_endian) {
  std::size_t pos = 0;
  auto token = [&]() {
    while (pos < bytes.size() && std::isspace(static_cast<unsigned char>(bytes[pos]))) ++pos;
    const std::size_t start = pos;
    while (pos < bytes.size() && !std::isspace(static_cast<unsigned char>(bytes[pos]))) ++pos;
    return bytes.substr(start, pos - start);
  };
  const std::string magic = token();
  if (magic != "Pf" && magic != "PF") return Bad(path, "not a PFM file");
  try {
    info->width = std::stoi(token());
    info->height = std::stoi(token());
    const double scale = std::stod(token());
    *little_endian = scale < 0;
  } catch (const std::exception&) {
    return Bad(path, "PFM header is malformed");
  }
  if (pos >= bytes.size()) return Bad(path, "PFM truncated after its header");
  *data_offset = pos + 1;  // exactly one whitespace byte ends the header
  info->channels = magic == "PF" ? 3 : 1;
  info->format = "pfm";
  if (info->width <= 0 || info->height <= 0) return Bad(path, "PFM has no pixels");
  const std::size_t needed = static_cast<std::size_t>(info->width) * info->height * info->channels * 4;
  if (bytes.size() - *data_offset < needed) return Bad(path, "PFM truncated (pixels missing)");
  return Status::Ok();
}

Status DecodePfmBytes(const std::string& path, const std::string& bytes, cv::Mat* image);

}  // namespace

namespace {
// The checks of ProbeImage on bytes already read (`path` names them in messages).
Status ProbeBytes(const std::string& path, const std::string& bytes, ImageInfo* info) {
  Status s;
  if (bytes.empty()) return Bad(path, "empty image file");
  static const unsigned char kPngMagic[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (bytes.size() >= 8 && std::memcmp(bytes.data(), kPngMagic, 8) == 0) {
    s = ProbePng(path, bytes, info);
  } else if (bytes.size() >= 3 && static_cast<unsigned char>(bytes[0]) == 0xFF &&
             static_cast<unsigned char>(bytes[1]) == 0xD8) {
    s = ProbeJpeg(path, bytes, info);
  } else if (bytes.size() >= 2 && bytes[0] == 'P' && (bytes[1] == 'f' || bytes[1] == 'F')) {
    std::size_t offset;
    bool little;
    s = ParsePfmHeader(path, bytes, info, &offset, &little);
  } else {
    return Bad(path, "not a PNG, JPEG or PFM image");
  }
  if (!s.ok()) return s;
  if (info->width <= 0 || info->height <= 0) return Bad(path, "image has no pixels");
  if (static_cast<long long>(info->width) * info->height > kMaxImagePixels) {
    return Bad(path, "image of " + std::to_string(info->width) + "x" + std::to_string(info->height) +
                         " pixels is larger than 2^28 pixels");
  }
  return Status::Ok();
}
}  // namespace

Status ProbeImage(const std::string& path, ImageInfo* info) {
  std::string bytes;
  const Status s = ReadFileToString(path, &bytes, kMaxImageFileBytes);
  if (!s.ok()) return s;
  return ProbeBytes(path, bytes, info);
}

Status DecodeImage(const std::string& path, bool grayscale, cv::Mat* image, ImageInfo* info_out) {
  // One read: the probe and the decoder work on the same bytes.
  std::string bytes;
  Status s = ReadFileToString(path, &bytes, kMaxImageFileBytes);
  if (!s.ok()) return s;
  ImageInfo info;
  s = ProbeBytes(path, bytes, &info);
  if (!s.ok()) return s;
  if (info_out) *info_out = info;
  if (info.format == "pfm") return DecodePfmBytes(path, bytes, image);
  cv::Mat decoded;
  s = info.format == "png" ? DecodePngBytes(path, bytes, grayscale, &decoded)
                           : DecodeJpegBytes(path, bytes, grayscale, &decoded);
  if (!s.ok()) return s;
  if (decoded.cols != info.width || decoded.rows != info.height) {
    return Bad(path, "decoded size differs from the header");
  }
  *image = decoded;
  return Status::Ok();
}

Status WritePfm(const std::string& path, const cv::Mat& image) {
  if (image.depth() != CV_32F || (image.channels() != 1 && image.channels() != 3)) {
    return InvalidArgument(path + ": PFM holds 32-bit float images with 1 or 3 channels");
  }
  std::string out = (image.channels() == 1 ? "Pf\n" : "PF\n") + std::to_string(image.cols) + " " +
                    std::to_string(image.rows) + "\n-1\n";
  const std::size_t row_bytes = static_cast<std::size_t>(image.cols) * image.channels() * 4;
  for (int y = image.rows - 1; y >= 0; --y) {  // PFM stores the bottom row first
    out.append(reinterpret_cast<const char*>(image.ptr(y)), row_bytes);
  }
  return WriteFileDirect(path, out);
}

Status ReadPfm(const std::string& path, cv::Mat* image) {
  std::string bytes;
  const Status s = ReadFileToString(path, &bytes, kMaxImageFileBytes);
  if (!s.ok()) return s;
  return DecodePfmBytes(path, bytes, image);
}

namespace {
Status DecodePfmBytes(const std::string& path, const std::string& bytes, cv::Mat* image) {
  Status s;
  ImageInfo info;
  std::size_t offset;
  bool little;
  s = ParsePfmHeader(path, bytes, &info, &offset, &little);
  if (!s.ok()) return s;
  if (!little) return Bad(path, "big-endian PFM is not supported");
  cv::Mat out(info.height, info.width, info.channels == 1 ? CV_32FC1 : CV_32FC3);
  const std::size_t row_bytes = static_cast<std::size_t>(info.width) * info.channels * 4;
  for (int y = 0; y < info.height; ++y) {
    std::memcpy(out.ptr(info.height - 1 - y), bytes.data() + offset + y * row_bytes, row_bytes);
  }
  *image = out;
  return Status::Ok();
}
}  // namespace

Status WritePng(const std::string& path, const cv::Mat& image) {
  std::string encoded;
  const Status s = EncodePng(image, &encoded);
  if (!s.ok()) return IoError(path + ": " + s.message());
  return WriteFileDirect(path, encoded);
}

Status ResolveInsideFolder(const std::string& folder, const std::string& relative,
                           std::string* absolute) {
  if (relative.empty()) return InvalidArgument("empty path");
  const fs::path rel(relative);
  if (rel.is_absolute()) return InvalidArgument("absolute path '" + relative + "' (must be relative to the session folder)");
  for (const auto& part : rel) {
    if (part == "..") return InvalidArgument("path '" + relative + "' leaves the session folder ('..')");
  }
  std::error_code ec;
  const fs::path root = fs::weakly_canonical(fs::absolute(folder), ec);
  if (ec) return IoError(folder + ": cannot resolve: " + ec.message());
  const fs::path resolved = fs::weakly_canonical(root / rel, ec);
  if (ec) return IoError(relative + ": cannot resolve: " + ec.message());
  // A symbolic link anywhere on the way may lead out: compare the resolved prefix.
  auto r = root.begin();
  auto p = resolved.begin();
  for (; r != root.end(); ++r, ++p) {
    if (p == resolved.end() || *p != *r) {
      return InvalidArgument("path '" + relative + "' leads out of the session folder (symbolic link)");
    }
  }
  *absolute = resolved.string();
  return Status::Ok();
}

}  // namespace perch
