#include "engine/session/image_codecs.h"

#include <csetjmp>
#include <cstdint>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <memory>
#include <utility>
#include <vector>

#include <jpeglib.h>
#include <libdeflate.h>
#include <png.h>
#include <zlib.h>

#include "engine/session/png_chunks.h"
#include "engine/session/session.h"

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
  const bool transparent = png_get_valid(png, info, PNG_INFO_tRNS) != 0;
  if (transparent) png_set_tRNS_to_alpha(png);
  if (grayscale) {
    if (depth == 16) png_set_strip_16(png);
    png_set_strip_alpha(png);
    if (colour & PNG_COLOR_MASK_COLOR) png_set_rgb_to_gray(png, 1, 0.299, 0.587);
    return;
  }
  if (depth == 16) png_set_swap(png);  // PNG is big-endian, cv::Mat holds the machine's order
  // No two-channel image: grey with alpha (stored, or from a tRNS chunk) as BGRA.
  if (colour == PNG_COLOR_TYPE_GRAY_ALPHA || (colour == PNG_COLOR_TYPE_GRAY && transparent)) png_set_gray_to_rgb(png);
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

// PNG's Paeth predictor (ISO/IEC 15948, 9.4) of a pixel from its left, upper and upper-left
// neighbours: the one nearest a + b - c, ties to a, then b. Chosen by masks, not branches: on
// a camera's noise the choice is a coin toss, and each mispredicted branch costs more than
// the whole pixel.
inline int Paeth(int a, int b, int c) {
  const int to_a = b - c, to_b = a - c;  // p - a and p - b, with p = a + b - c
  const int pa = std::abs(to_a), pb = std::abs(to_b), pc = std::abs(to_a + to_b);
  const int take_b = -static_cast<int>(pb <= pc);                // all ones when b beats c
  const int b_or_c = (b & take_b) | (c & ~take_b);
  const int take_a = -static_cast<int>((pa <= pb) & (pa <= pc));  // all ones when a wins
  return (a & take_a) | (b_or_c & ~take_a);
}

// Undoes one row's filter (type `filter`, one byte a pixel) into `out`; `up` is the row above
// (zeros above the first). False for a filter type PNG does not define. The left pixel is
// carried in a register: through memory, each pixel would wait for the last one's store.
bool Unfilter(int filter, const unsigned char* __restrict raw, const unsigned char* __restrict up,
              unsigned char* __restrict out, int n) {
  switch (filter) {
    case 0:
      std::memcpy(out, raw, static_cast<std::size_t>(n));
      return true;
    case 1:
      for (int x = 0, a = 0; x < n; ++x) out[x] = static_cast<unsigned char>(a = (raw[x] + a) & 0xFF);
      return true;
    case 2:
      for (int x = 0; x < n; ++x) out[x] = static_cast<unsigned char>(raw[x] + up[x]);
      return true;
    case 3:
      for (int x = 0, a = 0; x < n; ++x) out[x] = static_cast<unsigned char>(a = (raw[x] + ((a + up[x]) >> 1)) & 0xFF);
      return true;
    case 4:
      // Left of the first pixel a and c are 0: Paeth(0, b, 0) is b.
      for (int x = 0, a = 0, c = 0; x < n; ++x) {
        const int b = up[x];
        out[x] = static_cast<unsigned char>(a = (raw[x] + Paeth(a, b, c)) & 0xFF);
        c = b;
      }
      return true;
  }
  return false;
}

// kLanes Paeth rows at once (`raw` and `out` their rows, `up` the row above the first), as a
// wavefront: row j a pixel behind row j - 1, whose pixels it reads. Each row's chain of left
// neighbours is a dozen cycles a pixel long; side by side, the processor runs the rows' chains
// at the same time.
constexpr int kLanes = 2;
void UnfilterPaethLanes(const unsigned char* const* raw, const unsigned char* up, unsigned char* const* out, int n) {
  const unsigned char* above[kLanes] = {up};
  for (int j = 1; j < kLanes; ++j) above[j] = out[j - 1];
  int a[kLanes] = {}, c[kLanes] = {};
  for (int t = 0; t < n + kLanes - 1; ++t) {
#pragma GCC unroll 2
    for (int j = 0; j < kLanes; ++j) {
      const int x = t - j;
      if (x < 0 || x >= n) continue;
      const int b = above[j][x];
      out[j][x] = static_cast<unsigned char>(a[j] = (raw[j][x] + Paeth(a[j], b, c[j])) & 0xFF);
      c[j] = b;
    }
  }
}

// An 8-bit grey PNG's structure, checked (signature, chunk lengths and CRCs): its size and the
// pieces of its zlib stream, one per IDAT chunk, in order.
struct GreyPng {
  int width = 0, height = 0;
  std::vector<std::pair<const unsigned char*, uint32_t>> stream;
  std::size_t stream_bytes = 0;
};

// False for anything but 8-bit grey, deflate, adaptive filters, not interlaced, without
// transparency (libpng makes an alpha channel of tRNS), for any critical chunk not known here,
// and for a broken structure (png::WalkChunks).
bool ScanGreyPng(const std::string& bytes, GreyPng* png) {
  if (bytes.size() < png::kSignatureBytes || std::memcmp(bytes.data(), "\x89PNG\r\n\x1a\n", png::kSignatureBytes) != 0) {
    return false;
  }
  bool grey = true, ended = false;
  png::WalkChunks(bytes, [&](const png::Chunk& chunk) {
    const unsigned char* body = chunk.data;
    if (png->width == 0) {  // the first chunk: IHDR
      const uint32_t w = chunk.length == 13 ? png::BigEndian32(body) : 0, h = w ? png::BigEndian32(body + 4) : 0;
      grey = chunk.type == "IHDR" && w > 0 && h > 0 &&
             static_cast<uint64_t>(w) * h <= static_cast<uint64_t>(kMaxImagePixels) && body[8] == 8 && body[9] == 0 &&
             body[10] == 0 && body[11] == 0 && body[12] == 0;
      png->width = static_cast<int>(w);
      png->height = static_cast<int>(h);
      return grey;
    }
    if (chunk.type == "IDAT") {
      if (chunk.length > 0) png->stream.emplace_back(body, chunk.length);
      png->stream_bytes += chunk.length;
      return true;
    }
    ended = chunk.type == "IEND";
    grey = ended || (chunk.type != "tRNS" && (chunk.type[0] & 0x20));
    return grey && !ended;
  });
  return grey && ended && !png->stream.empty();
}

// A buffer of at least `size` bytes for one decode. Up to 16 MB (a 4000 x 4000 frame) it is
// the calling thread's, kept between calls: a new one each frame is fresh pages each frame,
// whose faults cost about as much as the inflating. Larger ones are `*large`, freed after.
// `second`: another of the thread's buffers, for a second use within the same decode.
std::vector<unsigned char>& ScratchBuffer(std::size_t size, std::vector<unsigned char>* large, bool second = false) {
  constexpr std::size_t kKeptBytes = std::size_t{16} << 20;
  thread_local std::vector<unsigned char> kept[2];
  std::vector<unsigned char>& buffer = size <= kKeptBytes ? kept[second ? 1 : 0] : *large;
  if (buffer.size() < size) buffer.resize(size);
  return buffer;
}

// Inflates the stream into exactly `size` bytes, with libdeflate (whole buffers: a stream in
// several IDAT chunks is put together first): false when it is broken, shorter, or longer, or
// when anything follows its end.
bool InflateExactly(const GreyPng& png, unsigned char* out, std::size_t size) {
  struct FreeDecompressor {
    void operator()(libdeflate_decompressor* d) const { libdeflate_free_decompressor(d); }
  };
  thread_local std::unique_ptr<libdeflate_decompressor, FreeDecompressor> decompressor(libdeflate_alloc_decompressor());
  if (!decompressor) return false;
  const unsigned char* stream = png.stream.front().first;
  std::vector<unsigned char> large;
  if (png.stream.size() > 1) {
    std::vector<unsigned char>& joined = ScratchBuffer(png.stream_bytes, &large, /*second=*/true);
    std::size_t at = 0;
    for (const auto& [piece, length] : png.stream) {
      std::memcpy(joined.data() + at, piece, length);
      at += length;
    }
    stream = joined.data();
  }
  std::size_t used = 0, produced = 0;
  return libdeflate_zlib_decompress_ex(decompressor.get(), stream, png.stream_bytes, out, size, &used, &produced) ==
             LIBDEFLATE_SUCCESS &&
         used == png.stream_bytes && produced == size;
}

// The common case without libpng: 8-bit grey, not interlaced, without transparency (what
// cameras' grey frames and Perch's own sessions are), whose output is the stored bytes either
// way `grayscale` asks. libpng decodes a 752 x 480 frame in 4.0 ms, most of it in its Paeth
// filter's one pixel at a time; this in about 2.3, of which libdeflate's inflating is 0.75.
// Anything else, and anything wrong (a chunk's CRC, the compressed data, a filter type, too
// much or too little data), returns false and goes to libpng, which then decodes it or says
// what is wrong, as before.
bool DecodeGreyPng(const std::string& bytes, cv::Mat* image) {
  GreyPng png;
  if (!ScanGreyPng(bytes, &png)) return false;
  // One filter byte and the row's pixels per row. Deflate expands at most 1032 times (RFC
  // 1951's longest match, 258 bytes, in 2 bits): a header promising more than its stream can
  // hold is refused before its buffer is made.
  const std::size_t stride = static_cast<std::size_t>(png.width) + 1;
  const std::size_t size = stride * static_cast<std::size_t>(png.height);
  if (size / 1032 > png.stream_bytes) return false;
  std::vector<unsigned char> large;
  std::vector<unsigned char>& filtered = ScratchBuffer(size, &large);
  if (!InflateExactly(png, filtered.data(), size)) return false;
  cv::Mat out(png.height, png.width, CV_8UC1);
  const std::vector<unsigned char> zeros(stride, 0);
  auto row = [&](int y) { return filtered.data() + stride * static_cast<std::size_t>(y); };
  for (int y = 0; y < png.height;) {
    const unsigned char* up = y > 0 ? out.ptr<unsigned char>(y - 1) : zeros.data();
    bool lanes = y + kLanes <= png.height;
    for (int j = 0; lanes && j < kLanes; ++j) lanes = row(y + j)[0] == 4;
    if (lanes) {
      const unsigned char* raw[kLanes];
      unsigned char* rows_out[kLanes];
      for (int j = 0; j < kLanes; ++j) {
        raw[j] = row(y + j) + 1;
        rows_out[j] = out.ptr<unsigned char>(y + j);
      }
      UnfilterPaethLanes(raw, up, rows_out, png.width);
      y += kLanes;
      continue;
    }
    if (!Unfilter(row(y)[0], row(y) + 1, up, out.ptr<unsigned char>(y), png.width)) return false;
    ++y;
  }
  *image = out;
  return true;
}

}  // namespace

Status DecodePngBytes(const std::string& path, const std::string& bytes, bool grayscale, cv::Mat* image) {
  if (DecodeGreyPng(bytes, image)) return Status::Ok();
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
  // The probe (ProbeBytes) holds images to kMaxImagePixels; so does this, for callers without it:
  // a header alone must not make a buffer of gigabytes.
  if (uint64_t{png_get_image_width(png, info)} * png_get_image_height(png, info) > static_cast<uint64_t>(kMaxImagePixels)) {
    png_destroy_read_struct(&png, &info, nullptr);
    return Bad(path, "png image larger than 2^28 pixels");
  }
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
