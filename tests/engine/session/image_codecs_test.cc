// Perch's PNG and JPEG codecs (libpng, libjpeg) against OpenCV's imgcodecs, the reference they
// replace: the same pixels both ways, every type Perch writes; and damaged data refused with
// the file's name, never half-decoded.
#include "engine/session/image_codecs.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <zlib.h>

#include "engine/session/image_io.h"
#include "tests/support/temp_dir.h"

namespace perch {
namespace {

using ::testing::HasSubstr;

// Noise with structure: a gradient plus a fixed pseudo-random pattern.
cv::Mat TestImage(int type) {
  cv::Mat image(37, 53, type);
  cv::RNG rng(7);
  rng.fill(image, cv::RNG::UNIFORM, 0, CV_MAT_DEPTH(type) == CV_16U ? 65535 : 255);
  return image;
}

std::string Bytes(const std::vector<uchar>& v) { return std::string(v.begin(), v.end()); }

double Difference(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return 1e9;
  return cv::norm(a, b, cv::NORM_INF);
}

TEST(ImageCodecsTest, PngRoundTripsEveryTypeAndOpenCvReadsTheSamePixels) {
  for (int type : {CV_8UC1, CV_8UC3, CV_8UC4, CV_16UC1, CV_16UC3}) {
    const cv::Mat image = TestImage(type);
    std::string png;
    ASSERT_TRUE(EncodePng(image, &png).ok()) << type;
    cv::Mat ours;
    ASSERT_TRUE(DecodePngBytes("x.png", png, false, &ours).ok()) << type;
    EXPECT_EQ(Difference(ours, image), 0) << type;
    const cv::Mat opencv = cv::imdecode(std::vector<uchar>(png.begin(), png.end()), cv::IMREAD_UNCHANGED);
    EXPECT_EQ(Difference(opencv, image), 0) << "OpenCV reads what we write, type " << type;
  }
}

TEST(ImageCodecsTest, PngDecodesAsOpenCvDoesToGreyAndColour) {
  for (int type : {CV_8UC1, CV_8UC3, CV_8UC4, CV_16UC1}) {
    std::vector<uchar> encoded;
    ASSERT_TRUE(cv::imencode(".png", TestImage(type), encoded));
    for (bool grey : {true, false}) {
      cv::Mat ours;
      ASSERT_TRUE(DecodePngBytes("x.png", Bytes(encoded), grey, &ours).ok());
      const cv::Mat opencv = cv::imdecode(encoded, grey ? cv::IMREAD_GRAYSCALE : cv::IMREAD_UNCHANGED);
      EXPECT_LE(Difference(ours, opencv), grey && CV_MAT_CN(type) > 1 ? 1 : 0) << type << (grey ? " grey" : " as stored");
    }
  }
}

// An 8-bit grey PNG made by hand (ISO/IEC 15948): row y filtered with filters[y % size], the
// zlib stream cut into IDAT chunks of `chunk` bytes, and optionally a tRNS chunk.
std::string HandMadeGreyPng(const cv::Mat& image, const std::vector<int>& filters, std::size_t chunk, bool trns = false) {
  auto be32 = [](uint32_t v) {
    return std::string{static_cast<char>(v >> 24), static_cast<char>(v >> 16), static_cast<char>(v >> 8), static_cast<char>(v)};
  };
  auto chunk_of = [&](const std::string& type, const std::string& body) {
    const std::string typed = type + body;
    const uLong crc = crc32(0L, reinterpret_cast<const Bytef*>(typed.data()), static_cast<uInt>(typed.size()));
    return be32(static_cast<uint32_t>(body.size())) + typed + be32(static_cast<uint32_t>(crc));
  };
  std::string filtered;
  for (int y = 0; y < image.rows; ++y) {
    const int f = filters[static_cast<std::size_t>(y) % filters.size()];
    filtered.push_back(static_cast<char>(f));
    for (int x = 0; x < image.cols; ++x) {
      const int a = x > 0 ? image.at<uchar>(y, x - 1) : 0, b = y > 0 ? image.at<uchar>(y - 1, x) : 0;
      const int c = x > 0 && y > 0 ? image.at<uchar>(y - 1, x - 1) : 0;
      const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
      const int paeth = pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
      const int predicted[5] = {0, a, b, (a + b) / 2, paeth};
      filtered.push_back(static_cast<char>(image.at<uchar>(y, x) - predicted[f]));
    }
  }
  std::vector<Bytef> z(compressBound(static_cast<uLong>(filtered.size())));
  uLongf z_size = static_cast<uLongf>(z.size());
  EXPECT_EQ(compress2(z.data(), &z_size, reinterpret_cast<const Bytef*>(filtered.data()),
                      static_cast<uLong>(filtered.size()), 6),
            Z_OK);
  std::string png = "\x89PNG\r\n\x1a\n";
  png += chunk_of("IHDR", be32(image.cols) + be32(image.rows) + std::string{8, 0, 0, 0, 0});
  if (trns) png += chunk_of("tRNS", std::string{0, 7});
  for (std::size_t at = 0; at < z_size; at += chunk) {
    png += chunk_of("IDAT", std::string(reinterpret_cast<const char*>(z.data()) + at, std::min<std::size_t>(chunk, z_size - at)));
  }
  return png + chunk_of("IEND", "");
}

// 8-bit grey PNGs decode without libpng (DecodeGreyPng): every filter type, alone and mixed,
// runs of Paeth rows of every length, several IDAT chunks, images of one row or column; the
// same pixels as OpenCV's libpng. A tRNS chunk goes to libpng, which makes an alpha of it.
TEST(ImageCodecsTest, GreyPngsDecodeAsOpenCvDoesWhateverTheirFilters) {
  const std::vector<std::vector<int>> filter_cycles = {{0}, {1}, {2}, {3}, {4}, {4, 4, 4, 1}, {0, 4, 2, 4, 4, 3}};
  for (const cv::Size size : {cv::Size(53, 37), cv::Size(1, 9), cv::Size(17, 1), cv::Size(752, 6)}) {
    cv::Mat image(size, CV_8UC1);
    cv::RNG(11).fill(image, cv::RNG::UNIFORM, 0, 256);
    for (const auto& filters : filter_cycles) {
      for (std::size_t chunk : {std::size_t{7}, std::size_t{1} << 20}) {
        const std::string png = HandMadeGreyPng(image, filters, chunk);
        for (bool grey : {true, false}) {
          cv::Mat ours;
          ASSERT_TRUE(DecodePngBytes("x.png", png, grey, &ours).ok()) << size << " filter " << filters[0];
          EXPECT_EQ(Difference(ours, image), 0) << size << " filters from " << filters[0] << ", chunk " << chunk;
        }
        const cv::Mat opencv = cv::imdecode(std::vector<uchar>(png.begin(), png.end()), cv::IMREAD_UNCHANGED);
        EXPECT_EQ(Difference(opencv, image), 0) << "the hand-made PNG is sound";
      }
    }
  }
  cv::Mat image(5, 6, CV_8UC1, cv::Scalar(9));
  const std::string transparent = HandMadeGreyPng(image, {4}, 64, /*trns=*/true);
  cv::Mat as_stored, grey;
  ASSERT_TRUE(DecodePngBytes("t.png", transparent, false, &as_stored).ok());
  EXPECT_EQ(as_stored.channels(), 4);  // grey and alpha as BGRA: no two-channel image
  ASSERT_TRUE(DecodePngBytes("t.png", transparent, true, &grey).ok());
  EXPECT_EQ(Difference(grey, image), 0);
}

// What the fast path refuses goes to libpng, which names the file: a filter type PNG does not
// define, a stream too short for the image, a chunk's CRC, a header of billions of pixels. A
// stream too long is libpng's to forgive (a warning), as before: the rows the header counts.
TEST(ImageCodecsTest, BrokenGreyPngsAreRefusedByName) {
  cv::Mat image(8, 8, CV_8UC1);
  cv::RNG(3).fill(image, cv::RNG::UNIFORM, 0, 256);
  cv::Mat taller(9, 8, CV_8UC1, cv::Scalar(1)), out;
  std::string bad_filter = HandMadeGreyPng(image, {5}, 1 << 20);
  std::string short_stream = HandMadeGreyPng(image, {0}, 1 << 20);
  std::string long_stream = HandMadeGreyPng(taller, {0}, 1 << 20);
  const std::size_t height_at = std::string("\x89PNG\r\n\x1a\n").size() + 8 + 4;
  short_stream[height_at + 3] = 9;  // IHDR says 9 rows, the stream holds 8
  long_stream[height_at + 3] = 8;   // IHDR says 8 rows, the stream holds 9
  for (std::string* png : {&short_stream, &long_stream}) {  // their IHDR's CRC made right again
    const uLong crc = crc32(0L, reinterpret_cast<const Bytef*>(png->data()) + 12, 17);
    for (int i = 0; i < 4; ++i) (*png)[29 + i] = static_cast<char>(crc >> (24 - 8 * i));
  }
  std::string bad_crc = HandMadeGreyPng(image, {0}, 1 << 20);
  bad_crc[40] ^= 1;  // a byte of the IDAT's data
  for (const std::string* png : {&bad_filter, &short_stream, &bad_crc}) {
    const Status s = DecodePngBytes("frames/000002.png", *png, true, &out);
    EXPECT_FALSE(s.ok());
    EXPECT_THAT(s.message(), HasSubstr("frames/000002.png: cannot decode the png data"));
  }
  // A header promising 2^32 pixels (grey, and colour for libpng's path): refused, not allocated.
  for (char colour : {'\0', '\2'}) {
    std::string huge = HandMadeGreyPng(image, {0}, 1 << 20);
    for (int i = 0; i < 8; ++i) huge[16 + i] = i % 4 == 1 ? '\1' : '\0';  // 65536 x 65536
    huge[25] = colour;
    const uLong crc = crc32(0L, reinterpret_cast<const Bytef*>(huge.data()) + 12, 17);
    for (int i = 0; i < 4; ++i) huge[29 + i] = static_cast<char>(crc >> (24 - 8 * i));
    const Status s = DecodePngBytes("huge.png", huge, true, &out);
    EXPECT_FALSE(s.ok());
    EXPECT_THAT(s.message(), HasSubstr("huge.png: png image larger than 2^28 pixels"));
  }
  ASSERT_TRUE(DecodePngBytes("frames/000002.png", long_stream, true, &out).ok());
  EXPECT_EQ(Difference(out, cv::imdecode(std::vector<uchar>(long_stream.begin(), long_stream.end()), cv::IMREAD_UNCHANGED)), 0);
  EXPECT_EQ(out.rows, 8);
}

TEST(ImageCodecsTest, JpegDecodesAsOpenCvDoes) {
  for (int type : {CV_8UC1, CV_8UC3}) {
    std::vector<uchar> encoded;
    ASSERT_TRUE(cv::imencode(".jpg", TestImage(type), encoded, {cv::IMWRITE_JPEG_QUALITY, 90}));
    for (bool grey : {true, false}) {
      cv::Mat ours;
      ASSERT_TRUE(DecodeJpegBytes("x.jpg", Bytes(encoded), grey, &ours).ok());
      const cv::Mat opencv = cv::imdecode(encoded, grey ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
      if (!grey && type == CV_8UC1) continue;  // OpenCV makes BGR of a grey JPEG; we keep it grey
      EXPECT_EQ(Difference(ours, opencv), 0) << type << (grey ? " grey" : " colour");
    }
  }
}

// Data whose structure is sound (what DecodeImage's probe checks) but whose compressed pixels
// are not: an error naming the file, no image.
TEST(ImageCodecsTest, DamagedPixelDataIsRefusedByName) {
  std::string png;
  ASSERT_TRUE(EncodePng(TestImage(CV_8UC1), &png).ok());
  std::string broken = png;
  const std::size_t idat = broken.find("IDAT");
  ASSERT_NE(idat, std::string::npos);
  for (std::size_t i = idat + 4; i < idat + 40; ++i) broken[i] = '\x55';
  cv::Mat image;
  Status s = DecodePngBytes("frames/000001.png", broken, true, &image);
  EXPECT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("frames/000001.png: cannot decode the png data"));
  EXPECT_TRUE(image.empty());
  EXPECT_FALSE(DecodePngBytes("short.png", png.substr(0, png.size() / 2), true, &image).ok());

  std::vector<uchar> jpeg;
  ASSERT_TRUE(cv::imencode(".jpg", TestImage(CV_8UC3), jpeg));
  std::string broken_jpeg = Bytes(jpeg);
  const std::size_t sof = broken_jpeg.find("\xFF\xC0");
  ASSERT_NE(sof, std::string::npos);
  broken_jpeg[sof + 9] = '\x07';  // the component count: 7, against the segment's length
  s = DecodeJpegBytes("DJI_0001.JPG", broken_jpeg, true, &image);
  EXPECT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("DJI_0001.JPG: cannot decode the jpeg data"));
  EXPECT_TRUE(image.empty());
}

TEST(ImageCodecsTest, UnsupportedTypesAreRefused) {
  std::string png;
  EXPECT_FALSE(EncodePng(cv::Mat(4, 4, CV_32FC1, cv::Scalar(1)), &png).ok());
  EXPECT_FALSE(EncodePng(cv::Mat(4, 4, CV_8UC2, cv::Scalar(1)), &png).ok());
  EXPECT_FALSE(EncodePng(cv::Mat(), &png).ok());
}

// Through the interface the rest of Perch uses: a file written by WritePng decodes to the same
// pixels, grey.
TEST(ImageCodecsTest, WritePngThenDecodeImage) {
  testing::TempDir dir;
  const cv::Mat image = TestImage(CV_8UC1);
  ASSERT_TRUE(WritePng(dir.File("g.png"), image).ok());
  cv::Mat back;
  ASSERT_TRUE(DecodeImage(dir.File("g.png"), true, &back).ok());
  EXPECT_EQ(Difference(back, image), 0);
}

}  // namespace
}  // namespace perch
