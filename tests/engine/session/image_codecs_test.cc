// Perch's PNG and JPEG codecs (libpng, libjpeg) against OpenCV's imgcodecs, the reference they
// replace: the same pixels both ways, every type Perch writes; and damaged data refused with
// the file's name, never half-decoded.
#include "engine/session/image_codecs.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <vector>

#include <opencv2/imgcodecs.hpp>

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
