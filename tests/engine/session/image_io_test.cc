#include "engine/session/image_io.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "tests/support/temp_dir.h"

namespace perch {
namespace {

using ::testing::HasSubstr;

TEST(ImageIoTest, PfmRoundTripIsExactAndTopRowFirst) {
  testing::TempDir dir;
  cv::Mat depth(5, 7, CV_32FC1);
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 7; ++x) depth.at<float>(y, x) = 1.0f + y * 0.25f + x * 1e-3f;
  ASSERT_TRUE(WritePfm(dir.File("d.pfm"), depth).ok());
  cv::Mat back;
  ASSERT_TRUE(ReadPfm(dir.File("d.pfm"), &back).ok());
  EXPECT_EQ(cv::norm(depth, back, cv::NORM_INF), 0.0);
  ImageInfo info;
  ASSERT_TRUE(ProbeImage(dir.File("d.pfm"), &info).ok());
  EXPECT_EQ(info.format, "pfm");
  EXPECT_EQ(info.width, 7);
  // OpenCV reads PFM too: the file is standard.
  cv::Mat opencv = cv::imread(dir.File("d.pfm"), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(opencv.empty());
  EXPECT_EQ(cv::norm(depth, opencv, cv::NORM_INF), 0.0);
}

TEST(ImageIoTest, TruncatedPfmIsRejected) {
  testing::TempDir dir;
  ASSERT_TRUE(WritePfm(dir.File("d.pfm"), cv::Mat(4, 4, CV_32FC1, cv::Scalar(2))).ok());
  const std::string bytes = testing::ReadAll(dir.File("d.pfm"));
  dir.Write("cut.pfm", bytes.substr(0, bytes.size() - 3));
  ImageInfo info;
  Status s = ProbeImage(dir.File("cut.pfm"), &info);
  EXPECT_EQ(s.code(), StatusCode::kDataLoss);
  EXPECT_THAT(s.message(), HasSubstr("cut.pfm: PFM truncated"));
}

TEST(ImageIoTest, ProbeReadsPngAndJpegSizesWithoutDecoding) {
  testing::TempDir dir;
  cv::Mat image(30, 40, CV_8UC3, cv::Scalar(10, 20, 30));
  ASSERT_TRUE(cv::imwrite(dir.File("a.png"), image));
  ASSERT_TRUE(cv::imwrite(dir.File("a.jpg"), image));
  for (const char* name : {"a.png", "a.jpg"}) {
    ImageInfo info;
    ASSERT_TRUE(ProbeImage(dir.File(name), &info).ok()) << name;
    EXPECT_EQ(info.width, 40);
    EXPECT_EQ(info.height, 30);
    EXPECT_EQ(info.channels, 3);
  }
}

TEST(ImageIoTest, EmptyImageFileIsRejected) {
  testing::TempDir dir;
  ImageInfo info;
  EXPECT_THAT(ProbeImage(dir.Write("e.png", ""), &info).message(), HasSubstr("empty image file"));
}

TEST(ImageIoTest, ResolveInsideFolder) {
  testing::TempDir dir;
  std::string out;
  EXPECT_TRUE(ResolveInsideFolder(dir.path().string(), "images/a.png", &out).ok());
  EXPECT_FALSE(ResolveInsideFolder(dir.path().string(), "/etc/passwd", &out).ok());
  EXPECT_FALSE(ResolveInsideFolder(dir.path().string(), "a/../../b", &out).ok());
  EXPECT_FALSE(ResolveInsideFolder(dir.path().string(), "", &out).ok());
}

}  // namespace
}  // namespace perch
