#include "engine/stereo/local_variance.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace perch {
namespace {

// What StereoEvaluator computed before: two float box filters, then E[g^2] - E[g]^2.
double BoxFilterVariance(const cv::Mat& grey, int u, int v) {
  cv::Mat g, mean, mean_sq;
  grey.convertTo(g, CV_32F);
  cv::boxFilter(g, mean, CV_32F, cv::Size(5, 5));
  cv::boxFilter(g.mul(g), mean_sq, CV_32F, cv::Size(5, 5));
  return mean_sq.at<float>(v, u) - std::pow(mean.at<float>(v, u), 2);
}

void ExpectSameAsBoxFilters(const cv::Mat& grey, int stride) {
  cv::Mat g, mean, mean_sq;
  grey.convertTo(g, CV_32F);
  cv::boxFilter(g, mean, CV_32F, cv::Size(5, 5));
  cv::boxFilter(g.mul(g), mean_sq, CV_32F, cv::Size(5, 5));
  const cv::Mat variance = SampledLocalVariance5x5(grey, stride);
  ASSERT_EQ(variance.rows, (grey.rows + stride - 1) / stride);
  ASSERT_EQ(variance.cols, (grey.cols + stride - 1) / stride);
  int differing = 0;
  for (int v = 0; v < grey.rows; v += stride) {
    for (int u = 0; u < grey.cols; u += stride) {
      const double expected = mean_sq.at<float>(v, u) - std::pow(mean.at<float>(v, u), 2);
      differing += variance.at<double>(v / stride, u / stride) != expected;  // to the bit
    }
  }
  EXPECT_EQ(differing, 0) << grey.cols << " x " << grey.rows << ", stride " << stride;
}

TEST(LocalVarianceTest, EqualsTheFloatBoxFiltersToTheBit) {
  std::mt19937 rng(7);
  for (const cv::Size size : {cv::Size(752, 480), cv::Size(31, 17), cv::Size(6, 5), cv::Size(3, 3), cv::Size(2, 9)}) {
    cv::Mat noise(size, CV_8UC1);
    cv::randu(noise, 0, 256);
    // Smooth ramps and flat patches too: the variance near zero is where the test's threshold
    // and the float rounding meet.
    cv::Mat smooth(size, CV_8UC1);
    for (int v = 0; v < size.height; ++v) {
      for (int u = 0; u < size.width; ++u) smooth.at<uint8_t>(v, u) = static_cast<uint8_t>((u / 7 + v / 3) % 256);
    }
    for (int stride : {1, 2, 3}) {
      ExpectSameAsBoxFilters(noise, stride);
      ExpectSameAsBoxFilters(smooth, stride);
    }
  }
}

TEST(LocalVarianceTest, KnownValues) {
  // A flat image has no variance; a checkerboard of 0 and 10 has about 25 in its 5 x 5 windows
  // (13 of one level and 12 of the other: 10^2 * 13 * 12 / 625).
  const cv::Mat flat(20, 20, CV_8UC1, cv::Scalar(77));
  EXPECT_EQ(SampledLocalVariance5x5(flat, 2).at<double>(5, 5), 0.0);
  cv::Mat checker(20, 20, CV_8UC1);
  for (int v = 0; v < 20; ++v) {
    for (int u = 0; u < 20; ++u) checker.at<uint8_t>(v, u) = (u + v) % 2 ? 10 : 0;
  }
  EXPECT_NEAR(SampledLocalVariance5x5(checker, 1).at<double>(10, 10), 24.96, 1e-3);
  EXPECT_EQ(SampledLocalVariance5x5(checker, 1).at<double>(10, 10), BoxFilterVariance(checker, 10, 10));
}

}  // namespace
}  // namespace perch
