#include "engine/stereo/block_matcher.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/support/rectified_pair.h"

namespace perch {
namespace {

struct Score {
  double valid_fraction = 0;   // of the pixels both views see, inside the search range
  double median_error_px = 0;  // |estimated - true| over valid pixels
  double bad_fraction = 0;     // valid pixels off by more than 1 px
};

Score Evaluate(const cv::Mat& estimate, const cv::Mat& truth, int num_disparities) {
  std::vector<double> errors;
  int considered = 0, bad = 0;
  for (int y = 0; y < truth.rows; ++y) {
    for (int x = num_disparities; x < truth.cols; ++x) {  // the right view sees x - d
      const float t = truth.at<float>(y, x);
      if (t <= 1 || t >= num_disparities - 1) continue;
      ++considered;
      const float e = estimate.at<float>(y, x);
      if (e <= 0) continue;
      errors.push_back(std::fabs(e - t));
      bad += std::fabs(e - t) > 1.0;
    }
  }
  Score s;
  if (considered == 0 || errors.empty()) return s;
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  s.valid_fraction = static_cast<double>(errors.size()) / considered;
  s.median_error_px = errors[errors.size() / 2];
  s.bad_fraction = static_cast<double>(bad) / errors.size();
  return s;
}

TEST(BlockMatcherTest, DefaultsAreValidAndRoundTrip) {
  std::string error;
  EXPECT_TRUE(BlockMatcherOptions{}.Check(&error)) << error;
  BlockMatcherOptions a;
  a.window = 7;
  a.prefilter = "none";
  BlockMatcherOptions b;
  ASSERT_TRUE(OptionsFromJson(OptionsToJson(a), &b).ok());
  EXPECT_EQ(OptionsToJson(a), OptionsToJson(b));
  a.window = 6;
  EXPECT_FALSE(a.Check(&error));
  EXPECT_THAT(error, ::testing::HasSubstr("window: must be odd"));
}

TEST(BlockMatcherTest, RecoversTheDisparityOfASimulatedBoxPair) {
  // The box at 2.19 m with a 0.3 m baseline: the floor at about 43 px, the box top at 49 px.
  const testing::RectifiedPair pair =
      testing::RenderRectifiedPair(PERCH_SCENARIO_DIR, "box", 2.19, 0.3, 5.0);
  ASSERT_FALSE(pair.left.empty());
  BlockMatcher matcher(BlockMatcherOptions{});
  cv::Mat disparity;
  matcher.Compute(pair.left, pair.right, &disparity);
  const Score s = Evaluate(disparity, pair.disparity, 64);
  // Of every pixel both views see (textured or not): the uniqueness, left-right, speckle and
  // edge filters trade coverage for few wrong matches.
  EXPECT_GT(s.valid_fraction, 0.85);
  EXPECT_LT(s.median_error_px, 0.25);
  EXPECT_LT(s.bad_fraction, 0.01);
}

TEST(BlockMatcherTest, SemiGlobalAggregationRecoversTheBoxPairMoreDensely) {
  // The same pair through matcher.aggregation = semi_global, with the same post-filters: the
  // smoothness penalties carry matches into what SAD alone finds ambiguous.
  const testing::RectifiedPair pair =
      testing::RenderRectifiedPair(PERCH_SCENARIO_DIR, "box", 2.19, 0.3, 5.0);
  ASSERT_FALSE(pair.left.empty());
  BlockMatcherOptions options;
  cv::Mat sad, semi_global;
  BlockMatcher(options).Compute(pair.left, pair.right, &sad);
  options.aggregation = "semi_global";
  BlockMatcher(options).Compute(pair.left, pair.right, &semi_global);
  const Score a = Evaluate(sad, pair.disparity, 64), b = Evaluate(semi_global, pair.disparity, 64);
  EXPECT_GT(b.valid_fraction, a.valid_fraction);
  EXPECT_LT(b.median_error_px, 0.25);
  EXPECT_LT(b.bad_fraction, 0.01);
  options.aggregation = "census";
  std::string error;
  EXPECT_FALSE(options.Check(&error));
  EXPECT_THAT(error, ::testing::HasSubstr("aggregation"));
}

// The SAD winner by brute force: every window summed afresh, the first disparity of least cost,
// the uniqueness test, the parabola's vertex; no left-right, speckle or edge filtering.
cv::Mat BruteForceSad(const cv::Mat& left, const cv::Mat& right, int min_disparity, int num_disparities, int window,
                      int uniqueness_percent = 0) {
  const int r = window / 2;
  cv::Mat out(left.size(), CV_32FC1, cv::Scalar(0));
  std::vector<int> cost(num_disparities);
  for (int y = r; y < left.rows - r; ++y) {
    for (int x = r; x < left.cols - r; ++x) {
      const int valid = std::min(num_disparities, x - r + 1);  // disparities min_disparity .. valid - 1
      if (valid - min_disparity < 3) continue;
      for (int d = min_disparity; d < valid; ++d) {
        int sum = 0;
        for (int dy = -r; dy <= r; ++dy) {
          for (int dx = -r; dx <= r; ++dx) {
            sum += std::abs(left.at<uint8_t>(y + dy, x + dx) - right.at<uint8_t>(y + dy, x + dx - d));
          }
        }
        cost[d] = sum;
      }
      const int best = static_cast<int>(std::min_element(cost.begin() + min_disparity, cost.begin() + valid) - cost.begin());
      if (best == min_disparity || best >= valid - 1) continue;
      // Uniqueness: no cost away from best +- 1 below ceil(best (100 + u) / 100).
      const int threshold = (cost[best] * (100 + uniqueness_percent) + 99) / 100;
      bool ambiguous = false;
      for (int d = min_disparity; d < valid; ++d) ambiguous |= std::abs(d - best) > 1 && cost[d] < threshold;
      if (ambiguous) continue;
      const double curvature = cost[best - 1] - 2.0 * cost[best] + cost[best + 1];
      const double offset = curvature > 0 ? std::clamp(0.5 * (cost[best - 1] - cost[best + 1]) / curvature, -0.5, 0.5) : 0.0;
      out.at<float>(y, x) = static_cast<float>(best + offset);
    }
  }
  return out;
}

// Two independent uniform random views (no true disparity: every winner is the SAD's own).
void RandomViews(int rows, int cols, uint64_t seed, cv::Mat* left, cv::Mat* right) {
  cv::RNG random(seed);
  left->create(rows, cols, CV_8UC1);
  right->create(rows, cols, CV_8UC1);
  random.fill(*left, cv::RNG::UNIFORM, 0, 256);
  random.fill(*right, cv::RNG::UNIFORM, 0, 256);
}

// The winner-take-all search with its uniqueness test alone, as the brute force does it: no
// presmoothing, left-right check, median, speckle removal or edge guard.
BlockMatcherOptions BareSadOptions(int num_disparities) {
  BlockMatcherOptions o;
  o.num_disparities = num_disparities;
  o.presmooth_sigma_px = 0;
  o.lr_max_diff_px = -1;
  o.speckle_window_px = 0;
  o.median_px = 0;
  o.edge_guard = false;
  return o;
}

// Both kernels (the AVX2 one where the processor has it, and the generic one), spans of one to
// eight 16-lane vectors, and a span past the vector kernel.
class BlockMatcherKernelTest : public ::testing::TestWithParam<bool> {
 protected:
  void SetUp() override { SetBlockMatcherSimd(GetParam()); }
  void TearDown() override { SetBlockMatcherSimd(true); }
};

TEST_P(BlockMatcherKernelTest, EqualsBruteForceSadOnRandomImages) {
  cv::Mat left, right;
  RandomViews(41, 97, 7, &left, &right);
  for (int window : {3, 5, 7}) {
    BlockMatcherOptions o = BareSadOptions(32);
    o.window = window;
    for (const char* prefilter : {"none", "xsobel"}) {
      for (int min_disparity : {0, 16}) {  // 16: a whole vector span, searched exactly
        for (int uniqueness : {0, 3, 10}) {
          o.prefilter = prefilter;
          o.uniqueness_percent = uniqueness;
          cv::Mat disparity;
          BlockMatcher(o).Compute(left, right, &disparity, min_disparity);
          const cv::Mat expected = BruteForceSad(PrefilterForMatching(left, o), PrefilterForMatching(right, o),
                                                 min_disparity, 32, window, uniqueness);
          EXPECT_EQ(cv::norm(disparity, expected, cv::NORM_INF), 0) << "window " << window << ", " << prefilter
                                                                   << ", from d = " << min_disparity
                                                                   << ", uniqueness " << uniqueness;
          EXPECT_GT(cv::countNonZero(expected), 100);
        }
      }
    }
  }
}

TEST_P(BlockMatcherKernelTest, EqualsBruteForceOverEverySpan) {
  cv::Mat left, right;
  RandomViews(30, 220, 11, &left, &right);
  BlockMatcherOptions o = BareSadOptions(144);
  o.uniqueness_percent = 3;
  // Spans of 144 (generic only) and 128 down to 16 disparities.
  for (int min_disparity : {0, 16, 32, 48, 64, 80, 96, 112, 128}) {
    cv::Mat disparity;
    BlockMatcher(o).Compute(left, right, &disparity, min_disparity);
    const cv::Mat expected = BruteForceSad(PrefilterForMatching(left, o), PrefilterForMatching(right, o), min_disparity,
                                           o.num_disparities, o.window, o.uniqueness_percent);
    EXPECT_EQ(cv::norm(disparity, expected, cv::NORM_INF), 0) << "from d = " << min_disparity;
    EXPECT_GT(cv::countNonZero(expected), 50) << "from d = " << min_disparity;
  }
}

INSTANTIATE_TEST_SUITE_P(Kernels, BlockMatcherKernelTest, ::testing::Values(true, false),
                         [](const ::testing::TestParamInfo<bool>& info) { return info.param ? "Simd" : "Generic"; });

// The search's start is rounded down to a whole vector span; what the rounding lets in below
// min_disparity is a depth the caller ruled out, and stays invalid.
TEST(BlockMatcherTest, NoDisparityBelowTheRequestedStart) {
  cv::Mat left, unused;
  RandomViews(40, 160, 12, &left, &unused);
  constexpr int kShift = 6;  // the scene's disparity everywhere
  cv::Mat right(left.size(), CV_8UC1, cv::Scalar(0));
  left(cv::Rect(kShift, 0, left.cols - kShift, left.rows)).copyTo(right(cv::Rect(0, 0, left.cols - kShift, left.rows)));
  const BlockMatcher matcher(BareSadOptions(32));
  auto count_at_shift = [&](int min_disparity) {
    cv::Mat disparity;
    matcher.Compute(left, right, &disparity, min_disparity);
    double lowest = 0;
    const cv::Mat valid = disparity > 0;
    if (cv::countNonZero(valid) > 0) cv::minMaxLoc(disparity, &lowest, nullptr, nullptr, nullptr, valid);
    EXPECT_TRUE(cv::countNonZero(valid) == 0 || lowest >= min_disparity) << "from d = " << min_disparity;
    return cv::countNonZero(cv::abs(disparity - kShift) < 0.5);
  };
  const int interior = (left.rows - 4) * (left.cols - 32 - 4);
  EXPECT_GT(count_at_shift(0), interior * 9 / 10);
  EXPECT_GT(count_at_shift(4), interior * 9 / 10);  // searched from 0 all the same: found
  EXPECT_EQ(count_at_shift(10), 0);                 // searched from 0 too, but ruled out
}

TEST(BlockMatcherTest, PresmoothingBlursBothViewsBeforeMatching) {
  cv::Mat left, right;
  RandomViews(40, 120, 8, &left, &right);
  BlockMatcherOptions smoothed;
  smoothed.num_disparities = 32;
  smoothed.presmooth_sigma_px = 1.0;
  BlockMatcherOptions plain = smoothed;
  plain.presmooth_sigma_px = 0;
  cv::Mat l, r, expected, disparity;
  cv::GaussianBlur(left, l, cv::Size(0, 0), 1.0);
  cv::GaussianBlur(right, r, cv::Size(0, 0), 1.0);
  BlockMatcher(plain).Compute(l, r, &expected);
  BlockMatcher(smoothed).Compute(left, right, &disparity);
  EXPECT_EQ(cv::norm(disparity, expected, cv::NORM_INF), 0);
}

TEST(BlockMatcherTest, RejectsAWindowWhoseCostsOverflow) {
  BlockMatcherOptions o;
  o.prefilter = "none";
  o.window = 17;  // 289 x 255 > 65535
  std::string error;
  EXPECT_FALSE(o.Check(&error));
  EXPECT_THAT(error, ::testing::HasSubstr("window"));
  o.prefilter = "xsobel";  // values up to 2 x 63: fits
  EXPECT_TRUE(o.Check(&error)) << error;
}

TEST(BlockMatcherTest, MedianReplacesAnIsolatedErrorAndFillsNoHole) {
  cv::Mat d(20, 20, CV_32FC1, cv::Scalar(30.0f));
  d.at<float>(5, 5) = 45.0f;  // a wrong match inside a surface
  d.at<float>(12, 12) = 0.0f; // a hole
  MedianOfValid(3, &d);
  EXPECT_FLOAT_EQ(d.at<float>(5, 5), 30.0f);
  EXPECT_FLOAT_EQ(d.at<float>(12, 12), 0.0f);
  EXPECT_FLOAT_EQ(d.at<float>(12, 13), 30.0f);
  BlockMatcherOptions o;
  std::string error;
  o.median_px = 4;
  EXPECT_FALSE(o.Check(&error));
  EXPECT_THAT(error, ::testing::HasSubstr("median_px"));
}

TEST(BlockMatcherTest, ResultDoesNotDependOnTheNumberOfThreads) {
  const testing::RectifiedPair pair =
      testing::RenderRectifiedPair(PERCH_SCENARIO_DIR, "box", 2.19, 0.3, 5.0);
  BlockMatcher matcher(BlockMatcherOptions{});
  cv::Mat one, many;
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  matcher.Compute(pair.left, pair.right, &one);
  cv::setNumThreads(4);
  matcher.Compute(pair.left, pair.right, &many);
  cv::setNumThreads(threads);
  EXPECT_EQ(cv::norm(one, many, cv::NORM_INF), 0.0);
}

// The fused prefilter is StereoBM's x-Sobel: cv::Sobel (3 x 3, borders replicated), clipped to
// +-cap and shifted by cap.
TEST(BlockMatcherTest, PrefilterEqualsClippedOpenCvSobel) {
  cv::RNG random(3);
  for (const cv::Size size : {cv::Size(97, 41), cv::Size(2, 5), cv::Size(752, 3)}) {
    cv::Mat image(size, CV_8UC1);
    random.fill(image, cv::RNG::UNIFORM, 0, 256);
    for (int cap : {1, 31, 63, 127}) {
      BlockMatcherOptions o;
      o.prefilter_cap = cap;
      cv::Mat sobel, expected;
      cv::Sobel(image, sobel, CV_16S, 1, 0, 3, 1, 0, cv::BORDER_REPLICATE);
      cv::max(cv::min(sobel, cap), -cap, sobel);
      sobel.convertTo(expected, CV_8U, 1.0, cap);
      EXPECT_EQ(cv::norm(PrefilterForMatching(image, o), expected, cv::NORM_INF), 0) << size << ", cap " << cap;
    }
  }
}

// On disparities in whole 1/16 px (so that float and fixed-point steps agree exactly), the
// run-length speckle filter removes exactly what OpenCV's flood fill removes.
TEST(BlockMatcherTest, SpeckleRemovalEqualsOpenCvFilterSpeckles) {
  cv::RNG random(5);
  int removed = 0, kept = 0;
  for (int trial = 0; trial < 20; ++trial) {
    // Blobs of random sizes and levels over a sloped surface, with holes and noise.
    cv::Mat fixed(90, 130, CV_16S);
    for (int y = 0; y < fixed.rows; ++y)
      for (int x = 0; x < fixed.cols; ++x) fixed.at<int16_t>(y, x) = static_cast<int16_t>(320 + x + y / 2);
    for (int b = 0; b < 60; ++b) {
      const cv::Point centre(random.uniform(0, fixed.cols), random.uniform(0, fixed.rows));
      const int radius = random.uniform(1, 9);
      const int value = random.uniform(0, 3) == 0 ? 0 : random.uniform(16, 900);
      cv::circle(fixed, centre, radius, value, -1);
    }
    for (int n = 0; n < 400; ++n) {
      fixed.at<int16_t>(random.uniform(0, fixed.rows), random.uniform(0, fixed.cols)) =
          static_cast<int16_t>(random.uniform(0, 2) ? 0 : random.uniform(16, 900));
    }
    const int max_size = random.uniform(1, 120);
    const int max_diff_16 = random.uniform(0, 40);
    cv::Mat disparity;
    fixed.convertTo(disparity, CV_32F, 1.0 / 16);
    const int valid_before = cv::countNonZero(fixed);
    cv::filterSpeckles(fixed, 0, max_size, max_diff_16);
    kept += cv::countNonZero(fixed);
    removed += valid_before - cv::countNonZero(fixed);
    RemoveSpeckles(max_size, max_diff_16 / 16.0, &disparity);
    cv::Mat expected;
    fixed.convertTo(expected, CV_32F, 1.0 / 16);
    ASSERT_EQ(cv::norm(disparity, expected, cv::NORM_INF), 0) << "trial " << trial << ", size " << max_size
                                                              << ", range " << max_diff_16 << "/16";
  }
  EXPECT_GT(removed, 1000);  // the cases exercise removal and survival both
  EXPECT_GT(kept, 1000);
}

TEST(BlockMatcherTest, EdgeGuardDisablesHalfAWindowAroundDisparityEdges) {
  cv::Mat d(20, 40, CV_32FC1, cv::Scalar(10));
  d(cv::Rect(20, 0, 20, 20)).setTo(20);  // a step at x = 20
  ApplyEdgeGuard(2, 1.0, 0, &d);
  for (int x = 0; x < 40; ++x) {
    const bool near_edge = x >= 17 && x <= 22;
    EXPECT_EQ(d.at<float>(10, x) == 0, near_edge) << x;
  }
}

// The occluded strip between a nearer surface (disparity 20) and the far one (10) is an edge
// too: half a window of each side beside it is disabled. A hole inside one surface, and a wide
// hole in a slanted one (its two sides 4 px apart over 30 px), are not.
TEST(BlockMatcherTest, EdgeGuardCoversTheBordersOfAnOcclusionHole) {
  cv::Mat d(20, 60, CV_32FC1, cv::Scalar(10));
  d(cv::Rect(30, 0, 30, 20)).setTo(20);
  d(cv::Rect(22, 0, 8, 20)).setTo(0);  // the strip the other view does not see, 8 px
  ApplyEdgeGuard(2, 1.0, kHoleEdgeJumpPx, &d);
  for (int x = 0; x < 60; ++x) {
    const bool cleared = x >= 19 && x <= 32;  // the hole 22..29 and 2 px beyond each end (21, 30)
    EXPECT_EQ(d.at<float>(10, x) == 0, cleared) << x;
  }
  cv::Mat off(20, 60, CV_32FC1, cv::Scalar(10));
  off(cv::Rect(30, 0, 30, 20)).setTo(20);
  off(cv::Rect(22, 0, 8, 20)).setTo(0);
  ApplyEdgeGuard(2, 1.0, 0, &off);
  EXPECT_EQ(cv::countNonZero(off), 60 * 20 - 8 * 20) << "0: holes are no edges";
  cv::Mat flat(20, 60, CV_32FC1, cv::Scalar(10));
  flat(cv::Rect(25, 8, 4, 4)).setTo(0);
  const cv::Mat flat_before = flat.clone();
  ApplyEdgeGuard(2, 1.0, kHoleEdgeJumpPx, &flat);
  EXPECT_EQ(cv::countNonZero(flat != flat_before), 0);
  cv::Mat slanted(20, 80, CV_32FC1);
  for (int x = 0; x < 80; ++x) slanted.col(x).setTo(10 + 0.1 * x);
  slanted(cv::Rect(20, 0, 40, 20)).setTo(0);  // 4 px of disparity across a 40 px hole
  const cv::Mat slanted_before = slanted.clone();
  ApplyEdgeGuard(2, 1.0, kHoleEdgeJumpPx, &slanted);
  EXPECT_EQ(cv::countNonZero(slanted != slanted_before), 0);
}

TEST(BlockMatcherTest, UniquenessRejectsRepetitiveTexture) {
  // Vertical stripes of period 8 px: every 8th disparity matches equally well.
  cv::Mat stripes(60, 200, CV_8UC1);
  for (int y = 0; y < 60; ++y)
    for (int x = 0; x < 200; ++x) stripes.at<uint8_t>(y, x) = (x / 4) % 2 ? 200 : 50;
  BlockMatcher matcher(BlockMatcherOptions{});
  cv::Mat disparity;
  matcher.Compute(stripes, stripes, &disparity);
  EXPECT_EQ(cv::countNonZero(disparity), 0);
}

// A textured square 20 px nearer than its textured background: the background just left of it
// is seen by the left view only (the right view has the square there), and winner-take-all
// finds it some wrong match. The left-right check alone (no uniqueness, median, speckle or edge
// guard) leaves that strip without a disparity and keeps both surfaces'.
TEST(BlockMatcherTest, LeftRightCheckClearsTheOccludedStripAndKeepsBothSurfaces) {
  cv::RNG random(7);
  cv::Mat background(120, 260, CV_8UC1), square(60, 60, CV_8UC1);
  random.fill(background, cv::RNG::UNIFORM, 0, 255);
  random.fill(square, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(background, background, cv::Size(3, 3), 0.8);
  cv::GaussianBlur(square, square, cv::Size(3, 3), 0.8);
  constexpr int kFar = 8, kNear = 28, kLeft = 120, kTop = 30;  // disparities; the square's place in the left view
  cv::Mat left = background.clone(), right(background.size(), CV_8UC1, cv::Scalar(0));
  background(cv::Rect(kFar, 0, background.cols - kFar, background.rows)).copyTo(right(cv::Rect(0, 0, background.cols - kFar, background.rows)));
  square.copyTo(left(cv::Rect(kLeft, kTop, 60, 60)));
  square.copyTo(right(cv::Rect(kLeft - kNear, kTop, 60, 60)));
  BlockMatcherOptions options;
  options.num_disparities = 48;
  options.presmooth_sigma_px = 0;
  options.uniqueness_percent = 0;
  options.median_px = 0;
  options.speckle_window_px = 0;
  options.edge_guard = false;
  cv::Mat checked, unchecked;
  BlockMatcher(options).Compute(left, right, &checked);
  options.lr_max_diff_px = -1;
  BlockMatcher(options).Compute(left, right, &unchecked);
  // The occluded strip: left-view columns whose background point the right view sees covered
  // by the square (kLeft - kNear + kFar <= x < kLeft), inside the window's reach of neither edge.
  const cv::Rect strip(kLeft - kNear + kFar + 3, kTop + 3, kNear - kFar - 6, 54);
  const cv::Rect near_surface(kLeft + 5, kTop + 5, 50, 50), far_surface(60, 5, 40, 110);
  EXPECT_GT(cv::countNonZero(unchecked(strip)), 0.9 * strip.area()) << "without the check the strip gets matches";
  EXPECT_LT(cv::countNonZero(checked(strip)), 0.1 * strip.area());
  for (const cv::Rect& r : {near_surface, far_surface}) {
    const int truth = r == near_surface ? kNear : kFar;
    int right_valid = 0;
    for (int y = r.y; y < r.br().y; ++y)
      for (int x = r.x; x < r.br().x; ++x) right_valid += std::fabs(checked.at<float>(y, x) - truth) < 0.5;
    EXPECT_GT(right_valid, 0.95 * r.area()) << "disparity " << truth;
  }
}

}  // namespace
}  // namespace perch
