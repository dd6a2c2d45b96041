#include "engine/landing/landing_map.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/core/options.h"
#include "engine/landing/square_extremes.h"

namespace perch {
namespace {

TEST(LandingMapTest, DefaultsAreValidAndRoundTrip) {
  std::string error;
  EXPECT_TRUE(LandingMapOptions{}.Check(&error)) << error;
  LandingMapOptions a;
  a.kernel_margin_px = 2;
  a.min_safe_confidence = 0.6;
  LandingMapOptions b;
  ASSERT_TRUE(OptionsFromJson(OptionsToJson(a), &b).ok());
  EXPECT_EQ(OptionsToJson(a), OptionsToJson(b));
  a.min_valid_fraction = 1.5;
  EXPECT_FALSE(a.Check(&error));
  EXPECT_THAT(error, ::testing::HasSubstr("min_valid_fraction"));
}

// Eq. 1, and what it means: with the baseline the pair selection asks for (b = h^2 / (f z_acc))
// the kernel is the vehicle's radius seen at the pixel's depth, r f / Z.
TEST(LandingMapTest, KernelFollowsEquationOne) {
  EXPECT_NEAR(KernelHalfWidthPx(0.13, 0.03, 315.0, 2.19, 52.0), 0.13 * 0.03 * 315.0 * 52.0 / (2.19 * 2.19), 1e-12);
  const double f = 315.0, h = 3.34, z_acc = 0.03, r = 0.13;
  const double b_min = h * h / (f * z_acc);
  for (double Z : {h, 3.07, 1.5}) {
    const double d = f * b_min / Z;
    EXPECT_NEAR(KernelHalfWidthPx(r, z_acc, f, h, d), r * f / Z, 1e-9) << Z;
  }
}

TEST(LandingMapTest, KernelStatisticsEqualBruteForce) {
  cv::RNG random(9);
  cv::Mat heights(37, 53, CV_32FC1), valid(37, 53, CV_8UC1);
  random.fill(heights, cv::RNG::UNIFORM, -0.5, 4.0);
  random.fill(valid, cv::RNG::UNIFORM, 0, 4);  // unknown, known, outside the view, filled
  const double cutoff = 0.2;
  const KernelStatistics stats(heights, valid, cutoff);
  for (int trial = 0; trial < 300; ++trial) {
    const int n = random.uniform(0, 12);
    const int u = random.uniform(n, heights.cols - n), v = random.uniform(n, heights.rows - n);
    double sum = 0, sum_sq = 0;
    int count = 0, below = 0, outside = 0, filled = 0;  // count: the measured heights
    for (int y = v - n; y <= v + n; ++y) {
      for (int x = u - n; x <= u + n; ++x) {
        const uint8_t state = valid.at<uint8_t>(y, x);
        outside += state == KernelStatistics::kUnobserved;
        if (state != 1 && state != KernelStatistics::kFilled) continue;
        const double z = heights.at<float>(y, x);
        below += z < cutoff;  // a filled pixel supports, or not, as a measured one
        if (state == KernelStatistics::kFilled) {
          ++filled;
          continue;
        }
        sum += z;
        sum_sq += z * z;
        ++count;
      }
    }
    const KernelStatistics::Window w = stats.At(u, v, n);
    EXPECT_EQ(w.pixels, (2 * n + 1) * (2 * n + 1));
    ASSERT_EQ(w.valid, count + filled);
    EXPECT_EQ(w.filled, filled);
    EXPECT_EQ(w.below_cutoff, below);
    EXPECT_EQ(w.outside, outside);
    if (count == 0) continue;
    const double mean = sum / count;
    double central = 0;  // two-pass variance, the numerically careful reference
    for (int y = v - n; y <= v + n; ++y)
      for (int x = u - n; x <= u + n; ++x)
        if (valid.at<uint8_t>(y, x) == 1) central += std::pow(heights.at<float>(y, x) - mean, 2);
    EXPECT_NEAR(w.mean_m, mean, 1e-9);
    EXPECT_NEAR(w.sigma_m, std::sqrt(central / count), 1e-6);
  }
  // The row form the mapper uses gives the same sums along a run of one half-width.
  const int n = 5, v = 20;
  std::vector<int> valid_count(heights.cols), below_count(heights.cols), outside_count(heights.cols),
      filled_count(heights.cols);
  std::vector<double> sum(heights.cols), sum_sq(heights.cols);
  std::vector<uint64_t> scratch(heights.cols);
  stats.Sums(v, n, n, heights.cols - n,
             {valid_count.data(), below_count.data(), outside_count.data(), filled_count.data(), sum.data(),
              sum_sq.data(), scratch.data()});
  for (int u = n; u < heights.cols - n; ++u) {
    const KernelStatistics::Window w = stats.At(u, v, n);
    EXPECT_EQ(valid_count[u], w.valid) << u;
    EXPECT_EQ(below_count[u], w.below_cutoff) << u;
    EXPECT_EQ(outside_count[u], w.outside) << u;
    EXPECT_EQ(filled_count[u], w.filled) << u;
    if (w.valid > w.filled) {
      EXPECT_NEAR(sum[u] / (w.valid - w.filled), w.mean_m, 1e-9) << u;
    }
  }
}

// The mapper's streamed statistics (a ring of 2 n_max + 2 integral rows, built row by row) give
// every window of every row exactly what the whole-frame integral images give.
TEST(LandingMapTest, StreamedKernelStatisticsEqualTheWholeFrames) {
  cv::RNG random(11);
  cv::Mat heights(61, 47, CV_32FC1), valid(61, 47, CV_8UC1);
  random.fill(heights, cv::RNG::UNIFORM, -0.5, 4.0);
  random.fill(valid, cv::RNG::UNIFORM, 0, 4);
  const double cutoff = 0.2;
  const KernelStatistics whole(heights, valid, cutoff);
  for (const int n_max : {0, 3, 9, 40}) {  // 40: the ring would exceed the frame, which it then holds whole
    KernelStatistics streamed;
    streamed.Stream(heights, valid, cutoff, n_max);
    for (int v = 0; v < heights.rows; ++v) {
      streamed.PrepareRow(v);
      for (int n = 0; n <= n_max; ++n) {
        if (v - n < 0 || v + n >= heights.rows || 2 * n + 1 > heights.cols) continue;
        for (int u = n; u < heights.cols - n; ++u) {
          const KernelStatistics::Window a = streamed.At(u, v, n), b = whole.At(u, v, n);
          ASSERT_EQ(a.valid, b.valid) << n_max << " " << u << "," << v << " n " << n;
          ASSERT_EQ(a.below_cutoff, b.below_cutoff);
          ASSERT_EQ(a.outside, b.outside);
          ASSERT_EQ(a.filled, b.filled);
          ASSERT_EQ(a.mean_m, b.mean_m);
          ASSERT_EQ(a.sigma_m, b.sigma_m);
        }
      }
    }
  }
}

// A down-looking camera 5 m above the ground over a 2 m high flat roof ([-1.2, 1.2] x [-1, 1] m)
// that carries a 0.5 m obstacle and has a patch without disparities; the pair's baseline is the
// one the pair selection would choose for z_acc = 5 cm, so the kernel is the vehicle's radius.
class ConstructedRoof : public ::testing::Test {
 protected:
  static constexpr double kF = 300, kCx = 200, kCy = 150, kAltitude = 5, kRoof = 2, kZacc = 0.05;
  static constexpr double kRadius = 0.3;

  void SetUp() override {
    vehicle_.radius_m = kRadius;
    mission_.ground_cutoff_m = 0.2;
    options_.depth_accuracy_m = kZacc;
    pair_.valid = true;
    pair_.baseline_m = kAltitude * kAltitude / (kF * kZacc);
    pair_.K_rect << kF, 0, kCx, 0, kF, kCy, 0, 0, 1;
    pair_.world_from_reference.rotation = Eigen::Quaterniond(Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix());
    pair_.world_from_reference.translation = Eigen::Vector3d(0, 0, kAltitude);
    pair_.disparity = cv::Mat(300, 400, CV_32FC1);
    for (int v = 0; v < 300; ++v) {
      for (int u = 0; u < 400; ++u) {
        pair_.disparity.at<float>(v, u) = static_cast<float>(kF * pair_.baseline_m / Depth(u, v));
      }
    }
    // The patch without disparities.
    for (int v = 0; v < 300; ++v)
      for (int u = 0; u < 400; ++u)
        if (InHole(u, v)) pair_.disparity.at<float>(v, u) = 0;
  }
  // The world (x, y) a pixel sees at height z.
  static Eigen::Vector2d Footprint(double u, double v, double z) {
    const double range = kAltitude - z;
    return {(u - kCx) / kF * range, -(v - kCy) / kF * range};
  }
  static bool OnRoof(const Eigen::Vector2d& p) { return std::abs(p.x()) <= 1.2 && std::abs(p.y()) <= 1.0; }
  static bool OnObstacle(const Eigen::Vector2d& p) { return std::abs(p.x() + 0.5) <= 0.1 && std::abs(p.y() - 0.5) <= 0.1; }
  static bool InHole(int u, int v) {
    const Eigen::Vector2d p = Footprint(u, v, kRoof);
    return std::abs(p.x() - 0.5) <= 0.1 && std::abs(p.y() + 0.5) <= 0.1;
  }
  static double Depth(int u, int v) {
    if (OnObstacle(Footprint(u, v, kRoof + 0.5))) return kAltitude - kRoof - 0.5;
    if (OnRoof(Footprint(u, v, kRoof))) return kAltitude - kRoof;
    return kAltitude;
  }
  // The pixel that sees roof point (x, y).
  static cv::Point Pixel(double x, double y, double z = kRoof) {
    const double range = kAltitude - z;
    return cv::Point(static_cast<int>(std::lround(kCx + x * kF / range)), static_cast<int>(std::lround(kCy - y * kF / range)));
  }
  LandingLabel LabelAt(const LandingMap& map, double x, double y, double z = kRoof) const {
    return static_cast<LandingLabel>(map.labels.at<uint8_t>(Pixel(x, y, z)));
  }
  LandingReason ReasonAt(const LandingMap& map, double x, double y, double z = kRoof) const {
    return static_cast<LandingReason>(map.reasons.at<uint8_t>(Pixel(x, y, z)));
  }

  LandingMapOptions options_;
  VehicleOptions vehicle_;
  MissionOptions mission_;  // the ground at z = 0
  StereoPair pair_;
};

TEST_F(ConstructedRoof, EachLabelClassWhereTheGeometrySaysSo) {
  const LandingMap map = LandingMapper(options_, vehicle_, mission_).Compute(pair_);
  EXPECT_EQ(LabelAt(map, 2.5, 0.0, 0.0), LandingLabel::kBelowRooftop);          // the ground
  EXPECT_EQ(LabelAt(map, 0.0, 0.0), LandingLabel::kSafe);                        // open roof
  EXPECT_EQ(LabelAt(map, 1.1, 0.0), LandingLabel::kInsufficientSpace);            // 10 cm from the edge
  EXPECT_EQ(LabelAt(map, -0.5, 0.5, kRoof + 0.5), LandingLabel::kUnsafe);         // on the obstacle
  EXPECT_EQ(LabelAt(map, -0.5, 0.25), LandingLabel::kUnsafe);                     // beside it
  EXPECT_EQ(LabelAt(map, 0.5, -0.25), LandingLabel::kInsufficientSpace);          // beside the hole
  EXPECT_EQ(LabelAt(map, 0.5, -0.5), LandingLabel::kNone);                        // in the hole
  // And why: the first test each pixel failed.
  EXPECT_EQ(ReasonAt(map, 2.5, 0.0, 0.0), LandingReason::kGround);
  EXPECT_EQ(ReasonAt(map, 0.0, 0.0), LandingReason::kSafe);
  EXPECT_EQ(ReasonAt(map, 1.1, 0.0), LandingReason::kRoofEdge);      // data enough, but ground in it
  EXPECT_EQ(ReasonAt(map, -0.5, 0.25), LandingReason::kObstacle);   // the rise guard
  EXPECT_EQ(ReasonAt(map, 0.5, -0.25), LandingReason::kMissingData);
  EXPECT_EQ(ReasonAt(map, 0.5, -0.5), LandingReason::kNoDisparity);
  EXPECT_STREQ(ReasonName(LandingReason::kMissingData), "missing_data");
  // Without the rise guard the obstacle shows in the height spread instead.
  LandingMapOptions spread_only = options_;
  spread_only.max_rise_accuracies = 0;
  EXPECT_EQ(ReasonAt(LandingMapper(spread_only, vehicle_, mission_).Compute(pair_), -0.5, 0.25), LandingReason::kNotPlanar);
  // A roof point 10 px from the image's left edge (the view cropped by 100 columns): its
  // footprint leaves the image.
  StereoPair cropped = pair_;
  cropped.disparity = pair_.disparity.colRange(100, 400).clone();
  cropped.K_rect(0, 2) = kCx - 100;
  const LandingMap cropped_map = LandingMapper(options_, vehicle_, mission_).Compute(cropped);
  const cv::Point near_edge = Pixel(-0.9, 0.0) - cv::Point(100, 0);
  ASSERT_EQ(near_edge.x, 10);
  EXPECT_EQ(static_cast<LandingReason>(cropped_map.reasons.at<uint8_t>(near_edge)), LandingReason::kImageBorder);
  EXPECT_EQ(static_cast<LandingLabel>(cropped_map.labels.at<uint8_t>(near_edge)), LandingLabel::kInsufficientSpace);
  // The open roof is level and exact: confidence 1 at the best point, on the roof.
  ASSERT_TRUE(map.has_best);
  EXPECT_EQ(static_cast<LandingLabel>(map.labels.at<uint8_t>(map.best_px)), LandingLabel::kSafe);
  EXPECT_NEAR(map.best_confidence, 1.0, 1e-6);
  EXPECT_NEAR(map.best_height_m, kRoof, 1e-4);
  EXPECT_LE(std::abs(map.best_world_m.x()), 1.2 - kRadius + 0.02);
  // World coordinates under a pixel: the roof point it sees.
  const cv::Vec3f p = map.world.at<cv::Vec3f>(Pixel(0.0, 0.0));
  EXPECT_NEAR(p[0], 0.0, 0.01);
  EXPECT_NEAR(p[1], 0.0, 0.01);
  EXPECT_NEAR(p[2], kRoof, 1e-4);
  EXPECT_TRUE(std::isnan(map.world.at<cv::Vec3f>(Pixel(0.5, -0.5))[0]));
}

// No safe pixel's kernel reaches past the roof edge: the safe area is the roof shrunk by the
// vehicle's radius (to within the pixel rounding of the kernel).
TEST_F(ConstructedRoof, SafeAreaKeepsTheVehicleRadiusFromTheEdge) {
  const LandingMap map = LandingMapper(options_, vehicle_, mission_).Compute(pair_);
  int safe = 0;
  for (int v = 0; v < map.labels.rows; ++v) {
    for (int u = 0; u < map.labels.cols; ++u) {
      if (static_cast<LandingLabel>(map.labels.at<uint8_t>(v, u)) != LandingLabel::kSafe) continue;
      ++safe;
      const Eigen::Vector2d p = Footprint(u, v, kRoof);
      EXPECT_LE(std::abs(p.x()), 1.2 - kRadius + 0.011) << u << "," << v;
      EXPECT_LE(std::abs(p.y()), 1.0 - kRadius + 0.011) << u << "," << v;
    }
  }
  EXPECT_EQ(safe, map.safe_pixels);
  EXPECT_GT(safe, 5000);
}

// Missing data that reaches the frame's edge is not the roof's to judge: nothing was seen there
// (the rectified view's blank corners, the strip the other view misses, the matcher's border). A
// footprint that takes in one such pixel leaves the observed view; the same share of missing
// data inside the view is within the 98 % rule.
TEST_F(ConstructedRoof, AFootprintReachingUnobservedPixelsLeavesTheView) {
  options_.max_hole_px = 0;  // no hole counts as its surface: the rule alone
  const cv::Point centre = Pixel(0.0, 0.0);
  // Eq. 1's half-width there (r f / Z = 30 px, rounded up), plus the margin, as the mapper
  // takes it (in float: the product lands a hair above 30).
  const float per_disparity = static_cast<float>(KernelHalfWidthPx(kRadius, kZacc, kF, kAltitude, 1.0));
  const int n = static_cast<int>(std::ceil(per_disparity * pair_.disparity.at<float>(centre))) + options_.kernel_margin_px;
  ASSERT_GE(n, 31);
  const int last_column = centre.x + n;
  // Inside the view: the window's last column missing over the window's own rows (1.6 % of it).
  StereoPair inside = pair_;
  inside.disparity = pair_.disparity.clone();
  inside.disparity(cv::Rect(last_column, centre.y - n, 1, 2 * n + 1)).setTo(0);
  const LandingMap inside_map = LandingMapper(options_, vehicle_, mission_).Compute(inside);
  EXPECT_EQ(static_cast<LandingReason>(inside_map.reasons.at<uint8_t>(centre)), LandingReason::kSafe);
  // Reaching the frame's edge: the same column missing from the top row to the bottom one.
  StereoPair outside = pair_;
  outside.disparity = pair_.disparity.clone();
  outside.disparity.col(last_column).setTo(0);
  const LandingMap outside_map = LandingMapper(options_, vehicle_, mission_).Compute(outside);
  EXPECT_EQ(static_cast<LandingReason>(outside_map.reasons.at<uint8_t>(centre)), LandingReason::kOutsideView);
  EXPECT_STREQ(ReasonName(LandingReason::kOutsideView), "outside_view");
  EXPECT_EQ(static_cast<LandingLabel>(outside_map.labels.at<uint8_t>(centre)), LandingLabel::kInsufficientSpace);
  // One column further the footprint no longer reaches it.
  EXPECT_EQ(static_cast<LandingReason>(outside_map.reasons.at<uint8_t>(centre - cv::Point(1, 0))), LandingReason::kSafe);
}

// A footprint that takes in a sliver of the obstacle: its height spread is small, so only the
// rise guard finds it (the spread test is made lenient here to show the guard on its own).
TEST_F(ConstructedRoof, RiseGuardCatchesAnObstacleAtTheFootprintsEdge) {
  options_.confidence_sigma_factor = 10;
  options_.kernel_margin_px = 0;  // the window exactly Eq. 1's
  // The obstacle's near edge in the image (its top is nearer, so it looks displaced), and a
  // roof point whose window (half-width 30 px: r f / Z) takes in its three nearest rows.
  const int edge_v = Pixel(-0.5, 0.4, kRoof + 0.5).y;
  const double y = (kCy - (edge_v + 30 - 3)) * (kAltitude - kRoof) / kF;
  options_.max_rise_accuracies = 0;
  EXPECT_EQ(LabelAt(LandingMapper(options_, vehicle_, mission_).Compute(pair_), -0.5, y), LandingLabel::kSafe);
  options_.max_rise_accuracies = 3;
  const LandingMap guarded = LandingMapper(options_, vehicle_, mission_).Compute(pair_);
  EXPECT_EQ(LabelAt(guarded, -0.5, y), LandingLabel::kUnsafe);
  EXPECT_LT(guarded.confidence.at<float>(Pixel(-0.5, y)), 1e-6);
  EXPECT_EQ(LabelAt(guarded, 0.0, 0.0), LandingLabel::kSafe);  // the open roof stays safe
}

// A lone low disparity in a footprint (the matcher's commonest outlier) is no drop; two adjacent
// ones are, and so is the lone one when drops may come from single points.
TEST_F(ConstructedRoof, ADropNeedsTwoAdjacentLowPoints) {
  const cv::Point centre = Pixel(0.0, 0.0), probe = centre + cv::Point(10, 10);
  const float low = static_cast<float>(kF * pair_.baseline_m / (kAltitude - kRoof + 0.3));  // 30 cm below the roof
  StereoPair lone = pair_;
  lone.disparity = pair_.disparity.clone();
  lone.disparity.at<float>(probe) = low;
  EXPECT_EQ(static_cast<LandingReason>(LandingMapper(options_, vehicle_, mission_).Compute(lone).reasons.at<uint8_t>(centre)),
            LandingReason::kSafe);
  LandingMapOptions single = options_;
  single.drop_needs_pair = false;
  EXPECT_EQ(static_cast<LandingReason>(LandingMapper(single, vehicle_, mission_).Compute(lone).reasons.at<uint8_t>(centre)),
            LandingReason::kObstacle);
  for (const cv::Size pair_size : {cv::Size(2, 1), cv::Size(1, 2)}) {
    StereoPair two = pair_;
    two.disparity = pair_.disparity.clone();
    two.disparity(cv::Rect(probe, pair_size)).setTo(low);
    EXPECT_EQ(static_cast<LandingReason>(LandingMapper(options_, vehicle_, mission_).Compute(two).reasons.at<uint8_t>(centre)),
              LandingReason::kObstacle)
        << pair_size;
  }
}

TEST_F(ConstructedRoof, ConfidenceFallsWithRoughness) {
  options_.max_rise_accuracies = 0;  // the spread's confidence alone
  cv::RNG random(4);
  LandingMapper mapper(options_, vehicle_, mission_);
  double previous = 2;
  for (double noise_px : {0.0, 0.5, 1.5}) {  // disparity noise -> height noise on the roof
    StereoPair noisy = pair_;
    noisy.disparity = pair_.disparity.clone();
    for (int v = 0; v < noisy.disparity.rows; ++v) {
      for (int u = 0; u < noisy.disparity.cols; ++u) {
        float& d = noisy.disparity.at<float>(v, u);
        if (d > 0) d += static_cast<float>(random.gaussian(noise_px));
      }
    }
    const LandingMap map = mapper.Compute(noisy);
    const float c = map.confidence.at<float>(Pixel(0.0, 0.0));
    EXPECT_LT(c, previous) << noise_px;
    previous = c;
  }
  // 1.5 px of disparity noise at d = 167 px is 2.7 cm of height noise, against sigma0 = 5 cm.
  EXPECT_LT(previous, 0.9);
}

// A small hole in the open roof (a 3 x 3 patch the matcher missed) is filled: it counts towards
// the footprint's 98 % either way, and with fill_heights_in_statistics off its interpolated
// heights stay out of the spread, so a footprint over it has the spread of the measured heights
// alone (the level roof's: 0).
TEST_F(ConstructedRoof, AFilledHoleSupportsWithOrWithoutItsHeightsInTheSpread) {
  const cv::Point centre = Pixel(0.0, 0.2);
  pair_.disparity(cv::Rect(centre.x - 1, centre.y - 1, 3, 3)).setTo(0);
  const cv::Point beside = Pixel(0.0, 0.0);
  for (const bool in_statistics : {true, false}) {
    LandingMapOptions options = options_;
    options.fill_heights_in_statistics = in_statistics;
    const LandingMap map = LandingMapper(options, vehicle_, mission_).Compute(pair_);
    EXPECT_EQ(static_cast<LandingReason>(map.reasons.at<uint8_t>(beside)), LandingReason::kSafe) << in_statistics;
    EXPECT_NEAR(map.height_sigma_m.at<float>(beside), 0.0, 1e-4) << in_statistics;
  }
  LandingMapOptions unfilled = options_;
  unfilled.max_hole_px = 0;  // the paper's rule: the hole is missing data
  unfilled.min_valid_fraction = 1.0;
  const LandingMap map = LandingMapper(unfilled, vehicle_, mission_).Compute(pair_);
  EXPECT_EQ(static_cast<LandingReason>(map.reasons.at<uint8_t>(beside)), LandingReason::kMissingData);
}

// The interpolated heights are a hole's mean, not the surface: on a tilted roof they pull the
// footprint's spread down when they count, and leave it as the measured heights say when not.
TEST_F(ConstructedRoof, AFilledHolesHeightsStayOutOfTheSpreadWhenAsked) {
  const cv::Point centre = Pixel(0.0, 0.2);
  for (int v = 0; v < pair_.disparity.rows; ++v) {
    for (int u = 0; u < pair_.disparity.cols; ++u) {
      float& d = pair_.disparity.at<float>(v, u);
      if (d > 0) d += 0.01f * static_cast<float>(v - centre.y);  // a tilt along the rows
    }
  }
  pair_.disparity(cv::Rect(centre.x - 4, centre.y - 4, 8, 8)).setTo(0);  // 64 px: filled
  double sigma[2];
  for (const bool in_statistics : {true, false}) {
    LandingMapOptions options = options_;
    options.fill_heights_in_statistics = in_statistics;
    const LandingMap map = LandingMapper(options, vehicle_, mission_).Compute(pair_);
    EXPECT_NE(static_cast<LandingReason>(map.reasons.at<uint8_t>(centre + cv::Point(0, 6))), LandingReason::kMissingData);
    sigma[in_statistics] = map.height_sigma_m.at<float>(centre + cv::Point(0, 6));
  }
  EXPECT_GT(sigma[false], 1.003 * sigma[true]);  // 0.7 % apart here
}

TEST(LandingMapTest, SquareExtremesEqualOpenCvMorphology) {
  cv::RNG random(12);
  for (int trial = 0; trial < 40; ++trial) {  // windows smaller and larger than the image
    cv::Mat in(random.uniform(1, 120), random.uniform(1, 200), CV_32FC1);
    random.fill(in, cv::RNG::UNIFORM, -5.0, 5.0);
    const int n = trial < 4 ? trial : random.uniform(0, 70);
    const cv::Mat square = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * n + 1, 2 * n + 1));
    cv::Mat expected_max, expected_min, max, min;
    cv::dilate(in, expected_max, square, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, -1e30);
    cv::erode(in, expected_min, square, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, 1e30);
    SquareMaximum(in, n, &max);
    SquareMinimum(in, n, &min);
    EXPECT_EQ(cv::norm(max, expected_max, cv::NORM_INF), 0) << in.size() << " n " << n;
    EXPECT_EQ(cv::norm(min, expected_min, cv::NORM_INF), 0) << in.size() << " n " << n;
  }
}

TEST(LandingMapTest, FillsOnlySmallHolesEnclosedByOneSurface) {
  // A plane of disparity 40 + x / 20 with three holes: small inside the plane, large inside
  // the plane, and small on a step of 5 px.
  cv::Mat d(60, 90, CV_32FC1);
  for (int v = 0; v < d.rows; ++v)
    for (int u = 0; u < d.cols; ++u) d.at<float>(v, u) = 40.0f + u / 20.0f + (u >= 60 ? 5.0f : 0.0f);
  d(cv::Rect(10, 10, 3, 3)).setTo(0);   // 9 px in the plane
  d(cv::Rect(25, 30, 12, 12)).setTo(0);  // 144 px in the plane
  d(cv::Rect(59, 20, 2, 3)).setTo(0);   // 6 px astride the step
  cv::Mat filled;
  FillSmallHoles(d, 64, 1.0, &filled);
  EXPECT_NEAR(filled.at<float>(11, 11), 40.0f + 11 / 20.0f, 0.1);
  EXPECT_EQ(filled.at<float>(35, 30), 0.0f);
  EXPECT_EQ(filled.at<float>(21, 59), 0.0f);
  EXPECT_EQ(cv::countNonZero(filled == 0), 144 + 6);
  EXPECT_EQ(filled.at<float>(0, 0), d.at<float>(0, 0));  // measured pixels are untouched
}

// The reference: a flood fill per hole that gathers every (hole pixel, valid 4-neighbour)
// contact, then the same rule.
cv::Mat FillSmallHolesByFloodFill(const cv::Mat& d, int max_area, float max_range) {
  cv::Mat out = d.clone(), seen(d.size(), CV_8UC1, cv::Scalar(0));
  const int dx[4] = {-1, 1, 0, 0}, dy[4] = {0, 0, -1, 1};
  for (int y0 = 0; y0 < d.rows; ++y0) {
    for (int x0 = 0; x0 < d.cols; ++x0) {
      if (d.at<float>(y0, x0) > 0 || seen.at<uint8_t>(y0, x0)) continue;
      std::vector<cv::Point> hole{{x0, y0}}, contacts_of;
      std::vector<float> contacts;
      seen.at<uint8_t>(y0, x0) = 1;
      for (std::size_t i = 0; i < hole.size(); ++i) {
        for (int k = 0; k < 4; ++k) {
          const cv::Point q(hole[i].x + dx[k], hole[i].y + dy[k]);
          if (q.x < 0 || q.y < 0 || q.x >= d.cols || q.y >= d.rows) continue;
          const float value = d.at<float>(q);
          if (value > 0) {
            contacts.push_back(value);
          } else if (!seen.at<uint8_t>(q)) {
            seen.at<uint8_t>(q) = 1;
            hole.push_back(q);
          }
        }
      }
      if (static_cast<int>(hole.size()) > max_area || contacts.empty()) continue;
      const auto [low, high] = std::minmax_element(contacts.begin(), contacts.end());
      if (*high - *low > max_range) continue;
      double sum = 0;
      for (float c : contacts) sum += c;
      for (const cv::Point& p : hole) out.at<float>(p) = static_cast<float>(sum / contacts.size());
    }
  }
  return out;
}

TEST(LandingMapTest, FillSmallHolesEqualsAFloodFill) {
  cv::RNG rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    // A smooth surface with a step, and holes of every size and shape: random blobs of zeros.
    cv::Mat d(60 + trial, 90, CV_32FC1);
    for (int y = 0; y < d.rows; ++y) {
      for (int x = 0; x < d.cols; ++x) d.at<float>(y, x) = 30.0f + 0.01f * x + (x > 50 ? 4.0f : 0.0f);
    }
    for (int k = 0; k < 40; ++k) {
      const cv::Point c(rng.uniform(0, d.cols), rng.uniform(0, d.rows));
      cv::circle(d, c, rng.uniform(0, 5), cv::Scalar(0), -1);
    }
    for (int k = 0; k < 200; ++k) d.at<float>(rng.uniform(0, d.rows), rng.uniform(0, d.cols)) = 0;
    const int max_area = 1 + trial * 4;
    cv::Mat filled;
    FillSmallHoles(d, max_area, 1.0, &filled);
    const cv::Mat expected = FillSmallHolesByFloodFill(d, max_area, 1.0f);
    ASSERT_LE(cv::norm(filled, expected, cv::NORM_INF), 1e-4) << trial;
    EXPECT_GT(cv::countNonZero(filled), cv::countNonZero(d)) << trial;  // something was filled
  }
}

TEST(LandingMapTest, ColoursFollowThePaper) {
  EXPECT_EQ(LabelColourBgr(LandingLabel::kBelowRooftop), cv::Vec3b(0, 190, 0));  // green
  EXPECT_GT(LabelColourBgr(LandingLabel::kUnsafe)[2], 200);                     // red
  EXPECT_GT(LabelColourBgr(LandingLabel::kSafe)[0], 200);                       // blue
  const cv::Vec3b orange = LabelColourBgr(LandingLabel::kInsufficientSpace);
  EXPECT_GT(orange[2], 200);
  EXPECT_GT(orange[1], 100);
  EXPECT_STREQ(LabelName(LandingLabel::kSafe), "safe landing area");
}

}  // namespace
}  // namespace perch
