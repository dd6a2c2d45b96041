// Image files of a session: header probing without decoding (format, size, truncation), safe
// decoding, PFM (Middlebury's 32-bit float format) for depth and disparity, and resolving a
// session-relative path without ever leaving the session folder.
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "engine/core/status.h"

namespace perch {

struct ImageInfo {
  std::string format;  // "png", "jpeg", "pfm"
  int width = 0;
  int height = 0;
  int channels = 0;
};

// Reads the header and walks the file's structure: a PNG must end with IEND and every chunk's
// CRC must match; a JPEG must reach its end-of-image marker; a PFM must hold all its pixels.
// Errors name the file. Never decodes the pixels.
Status ProbeImage(const std::string& path, ImageInfo* info);

// Probes (as ProbeImage) and decodes, reading the file once; a truncated file is refused before
// it could be half-decoded. `grayscale`: 8-bit single channel; otherwise as stored. `info`
// (optional) receives what the probe found.
Status DecodeImage(const std::string& path, bool grayscale, cv::Mat* image, ImageInfo* info = nullptr);

// Writers go straight to `path` (no temporary file, no fsync): sessions are written into a
// staging folder that SessionFolderWriter renames into place, which is what makes them atomic.
Status WritePfm(const std::string& path, const cv::Mat& image);  // CV_32FC1 or CV_32FC3
Status WritePng(const std::string& path, const cv::Mat& image);
Status ReadPfm(const std::string& path, cv::Mat* image);  // top row first, as in memory

// `relative` inside `folder`: refuses absolute paths, "..", and symbolic links that lead out.
// On success `*absolute` is the resolved path.
Status ResolveInsideFolder(const std::string& folder, const std::string& relative,
                           std::string* absolute);

}  // namespace perch
