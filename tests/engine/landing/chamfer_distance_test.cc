#include "engine/landing/chamfer_distance.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace perch {
namespace {

// Pixels where the truncated distance differs from OpenCV's (times 65536, truncated alike).
int DifferingFromOpenCv(const cv::Mat& mask, int cap) {
  cv::Mat reference;
  cv::distanceTransform(mask, reference, cv::DIST_L2, 3);
  const cv::Mat ours = TruncatedChamferDistance(mask, cap);
  int differing = 0;
  for (int v = 0; v < mask.rows; ++v) {
    for (int u = 0; u < mask.cols; ++u) {
      const double expected = std::min<double>(reference.at<float>(v, u) * double{kChamferUnit}, cap);
      differing += ours.at<int>(v, u) != expected;
    }
  }
  return differing;
}

TEST(ChamferDistanceTest, EqualsOpenCvsMaskThreeL2BelowTheCap) {
  std::mt19937 rng(11);
  for (const cv::Size size : {cv::Size(200, 120), cv::Size(37, 5), cv::Size(1, 9), cv::Size(9, 1)}) {
    for (const double zero_share : {0.002, 0.02, 0.3}) {
      cv::Mat mask(size, CV_8UC1, cv::Scalar(1));
      std::bernoulli_distribution zero(zero_share);
      for (int v = 0; v < size.height; ++v) {
        for (int u = 0; u < size.width; ++u) mask.at<uint8_t>(v, u) = zero(rng) ? 0 : 255;
      }
      for (const int cap : {9 * kChamferUnit, 1000 * kChamferUnit}) {
        EXPECT_EQ(DifferingFromOpenCv(mask, cap), 0) << size << ", zeros " << zero_share << ", cap " << cap;
      }
    }
  }
  // Shapes with long straight and diagonal edges, as a target's top seen from above.
  cv::Mat shapes(160, 240, CV_8UC1, cv::Scalar(0));
  cv::rectangle(shapes, cv::Rect(20, 30, 150, 90), cv::Scalar(255), cv::FILLED);
  cv::circle(shapes, cv::Point(190, 60), 40, cv::Scalar(255), cv::FILLED);
  cv::line(shapes, cv::Point(0, 159), cv::Point(239, 0), cv::Scalar(0), 3);
  EXPECT_EQ(DifferingFromOpenCv(shapes, 9 * kChamferUnit), 0);
  EXPECT_EQ(DifferingFromOpenCv(shapes, 1000 * kChamferUnit), 0);
}

TEST(ChamferDistanceTest, KnownDistancesAndTheCap) {
  // One zero pixel in a row: its neighbours are 0.955 px away, two steps 1.91; a diagonal
  // neighbour 1.3693; far pixels stop at the cap.
  cv::Mat mask(5, 40, CV_8UC1, cv::Scalar(255));
  mask.at<uint8_t>(2, 2) = 0;
  const cv::Mat d = TruncatedChamferDistance(mask, 5 * kChamferUnit);
  EXPECT_EQ(d.at<int>(2, 2), 0);
  EXPECT_NEAR(d.at<int>(2, 3) / double{kChamferUnit}, 0.955, 1e-4);
  EXPECT_NEAR(d.at<int>(2, 4) / double{kChamferUnit}, 1.91, 1e-4);
  EXPECT_NEAR(d.at<int>(3, 3) / double{kChamferUnit}, 1.3693, 1e-4);
  EXPECT_EQ(d.at<int>(2, 39), 5 * kChamferUnit);
  // Without any zero pixel everything is far.
  const cv::Mat none = TruncatedChamferDistance(cv::Mat(4, 4, CV_8UC1, cv::Scalar(1)), 3 * kChamferUnit);
  EXPECT_EQ(cv::countNonZero(none != 3 * kChamferUnit), 0);
}

}  // namespace
}  // namespace perch
