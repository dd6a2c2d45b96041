// PNG and JPEG pixels through libpng and libjpeg themselves. OpenCV's imgcodecs would do the
// same, but Debian's build links GDAL, GDCM, Poppler and about a hundred other libraries, which
// every command then loads at start-up (0.14 s of `perch --version`'s 0.14 s). image_io.h is the
// interface the rest of Perch uses: these work on bytes already read and checked there.
//
// Decoding gives the pixels as stored (no EXIF rotation: a session's intrinsics and poses refer
// to the sensor's rows and columns). `grayscale`: 8-bit single channel, colour converted with
// the ITU-R 601 weights (0.299, 0.587, 0.114), a JPEG's luma taken as it is; otherwise 8 or 16
// bits, 1, 3 (BGR) or 4 (BGRA) channels, as cv::Mat holds them.
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "engine/core/status.h"

namespace perch {

// `path` names the file in errors.
Status DecodePngBytes(const std::string& path, const std::string& bytes, bool grayscale, cv::Mat* image);
Status DecodeJpegBytes(const std::string& path, const std::string& bytes, bool grayscale, cv::Mat* image);
// 8 or 16 bits, 1, 3 (BGR) or 4 (BGRA) channels; zlib level 1, Huffman coding only (camera
// frames carry sensor noise that defeats LZ77's matches: three times faster for a few per cent).
Status EncodePng(const cv::Mat& image, std::string* png);

}  // namespace perch
