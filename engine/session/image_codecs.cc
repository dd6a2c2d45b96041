#include "engine/session/image_codecs.h"

#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include <jpeglib.h>
#include <png.h>
#include <zlib.h>

namespace perch {
namespace {

Status Bad(const std::string& path, const std::string& what) { return InvalidArgument(path + ": " + what); }

// libpng and libjpeg report errors by longjmp. Everything a decoder fills lives on the heap,
// reached through a pointer set before setjmp and never changed after it, so nothing the jump
// skips holds an indeterminate value.
struct PngRead {
  const unsigned char* data = nullptr;
  std::size_t size = 0, at = 0;
  char error[200] = "";
  cv::Mat image;
  std::vector<png_bytep> rows;
};

void PngReadFromMemory(png_structp png, png_bytep out, png_size_t n) {
  auto* read = static_cast<PngRead*>(png_get_io_ptr(png));
  if (n > read->size - read->at) png_error(png, "the data ends early");
  std::memcpy(out, read->data + read->at, n);
  read->at += n;
}

void OnPngError(png_structp png, png_const_charp message) {
  char* error = static_cast<char*>(png_get_error_ptr(png));
  std::snprintf(error, sizeof(PngRead::error), "%s", message);
  png_longjmp(png, 1);
}

void OnPngWarning(png_structp, png_const_charp) {}  // recoverable: as every viewer, go on

// Sets the transformations to 8-bit grey, or to OpenCV's channel order at the stored depth.
void ChooseOutput(png_structp png, png_infop info, bool grayscale) {
  const int colour = png_get_color_type(png, info), depth = png_get_bit_depth(png, info);
  if (colour == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (colour == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
  if (grayscale) {
    if (depth == 16) png_set_strip_16(png);
    png_set_strip_alpha(png);
    if (colour & PNG_COLOR_MASK_COLOR) png_set_rgb_to_gray(png, 1, 0.299, 0.587);
    return;
  }
  if (depth == 16) png_set_swap(png);  // PNG is big-endian, cv::Mat holds the machine's order
  if (colour == PNG_COLOR_TYPE_GRAY_ALPHA) png_set_gray_to_rgb(png);  // no two-channel image: BGRA
  png_set_bgr(png);
}

struct JpegRead {
  jpeg_error_mgr manager;  // first: libjpeg's pointer to it is a pointer to the whole
  std::jmp_buf jump;
  char error[JMSG_LENGTH_MAX] = "";
  cv::Mat image;
};

void OnJpegError(j_common_ptr jpeg) {
  auto* read = reinterpret_cast<JpegRead*>(jpeg->err);
  (*jpeg->err->format_message)(jpeg, read->error);
  std::longjmp(read->jump, 1);
}

void OnJpegMessage(j_common_ptr, int) {}  // warnings (a corrupt marker skipped): go on

void PngWriteToString(png_structp png, png_bytep data, png_size_t n) {
  static_cast<std::string*>(png_get_io_ptr(png))->append(reinterpret_cast<const char*>(data), n);
}

void PngFlush(png_structp) {}

struct PngWrite {
  char error[200] = "";
  std::string* out = nullptr;
  std::vector<png_bytep> rows;
};

}  // namespace

Status DecodePngBytes(const std::string& path, const std::string& bytes, bool grayscale, cv::Mat* image) {
  const auto read = std::make_unique<PngRead>();
  read->data = reinterpret_cast<const unsigned char*>(bytes.data());
  read->size = bytes.size();
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, read->error, OnPngError, OnPngWarning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    return Internal(path + ": cannot start the PNG decoder");
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return Bad(path, std::string("cannot decode the png data: ") + read->error);
  }
  png_set_read_fn(png, read.get(), PngReadFromMemory);
  png_read_info(png, info);
  ChooseOutput(png, info, grayscale);
  png_read_update_info(png, info);
  const int width = static_cast<int>(png_get_image_width(png, info));
  const int height = static_cast<int>(png_get_image_height(png, info));
  const int channels = png_get_channels(png, info);
  const int depth = png_get_bit_depth(png, info) == 16 ? CV_16U : CV_8U;
  read->image.create(height, width, CV_MAKETYPE(depth, channels));
  read->rows.resize(static_cast<std::size_t>(height));
  for (int y = 0; y < height; ++y) read->rows[y] = read->image.ptr(y);
  png_read_image(png, read->rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  *image = read->image;
  return Status::Ok();
}

Status DecodeJpegBytes(const std::string& path, const std::string& bytes, bool grayscale, cv::Mat* image) {
  const auto read = std::make_unique<JpegRead>();
  const auto jpeg = std::make_unique<jpeg_decompress_struct>();
  jpeg->err = jpeg_std_error(&read->manager);
  read->manager.error_exit = OnJpegError;
  read->manager.emit_message = OnJpegMessage;
  if (setjmp(read->jump)) {
    jpeg_destroy_decompress(jpeg.get());
    return Bad(path, std::string("cannot decode the jpeg data: ") + read->error);
  }
  jpeg_create_decompress(jpeg.get());
  jpeg_mem_src(jpeg.get(), reinterpret_cast<const unsigned char*>(bytes.data()), static_cast<unsigned long>(bytes.size()));
  jpeg_read_header(jpeg.get(), TRUE);
  if (jpeg->num_components != 1 && jpeg->num_components != 3) {
    jpeg_destroy_decompress(jpeg.get());
    return Bad(path, "a JPEG of " + std::to_string(jpeg->num_components) + " components (CMYK?) is not supported");
  }
  // Grey: the luma as stored (libjpeg skips the chroma); colour: BGR, as cv::Mat holds it.
  jpeg->out_color_space = grayscale ? JCS_GRAYSCALE : JCS_EXT_BGR;
  jpeg_start_decompress(jpeg.get());
  read->image.create(static_cast<int>(jpeg->output_height), static_cast<int>(jpeg->output_width),
                     CV_MAKETYPE(CV_8U, jpeg->output_components));
  while (jpeg->output_scanline < jpeg->output_height) {
    JSAMPROW row = read->image.ptr(static_cast<int>(jpeg->output_scanline));
    jpeg_read_scanlines(jpeg.get(), &row, 1);
  }
  jpeg_finish_decompress(jpeg.get());
  jpeg_destroy_decompress(jpeg.get());
  *image = read->image;
  return Status::Ok();
}

Status EncodePng(const cv::Mat& image, std::string* out) {
  const int channels = image.channels();
  if ((image.depth() != CV_8U && image.depth() != CV_16U) || (channels != 1 && channels != 3 && channels != 4) ||
      image.empty()) {
    return InvalidArgument("PNG holds 8- or 16-bit images of 1, 3 or 4 channels");
  }
  const auto write = std::make_unique<PngWrite>();
  write->out = out;
  out->clear();
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, write->error, OnPngError, OnPngWarning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    return Internal("cannot start the PNG encoder");
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return Internal(std::string("cannot encode PNG: ") + write->error);
  }
  png_set_write_fn(png, write->out, PngWriteToString, PngFlush);
  const int colour = channels == 1 ? PNG_COLOR_TYPE_GRAY : channels == 3 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_RGB_ALPHA;
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.cols), static_cast<png_uint_32>(image.rows),
               image.depth() == CV_16U ? 16 : 8, colour, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 1);
  png_set_compression_strategy(png, Z_HUFFMAN_ONLY);
  png_write_info(png, info);
  if (channels > 1) png_set_bgr(png);
  if (image.depth() == CV_16U) png_set_swap(png);
  write->rows.resize(static_cast<std::size_t>(image.rows));
  for (int y = 0; y < image.rows; ++y) write->rows[y] = const_cast<png_bytep>(image.ptr(y));
  png_write_image(png, write->rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return Status::Ok();
}

}  // namespace perch
