#include "engine/stereo/scale_filter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Geometry>

namespace perch {
namespace {

std::vector<Eigen::Vector3d> RandomPoints(int n, std::mt19937* random) {
  std::uniform_real_distribution<double> lateral(-2, 2), depth(1.5, 2.5);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < n; ++i) points.emplace_back(lateral(*random), lateral(*random), depth(*random));
  return points;
}

TEST(AlignedScaleTest, RecoversAKnownSimilarityDespiteOutliers) {
  std::mt19937 random(5);
  const std::vector<Eigen::Vector3d> src = RandomPoints(200, &random);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.2, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(0.3, -0.1, 0.05);
  std::normal_distribution<double> noise(0, 0.002);
  std::vector<Eigen::Vector3d> dst;
  for (std::size_t i = 0; i < src.size(); ++i) {
    Eigen::Vector3d p = 0.37 * R * src[i] + t + Eigen::Vector3d(noise(random), noise(random), noise(random));
    if (i % 20 == 0) p += Eigen::Vector3d(0.5, 0, 0.5);  // 5 % gross outliers
    dst.push_back(p);
  }
  double sigma = 0;
  const double scale = AlignedScale(src, dst, &sigma);
  EXPECT_NEAR(scale, 0.37, 0.37 * 1e-3);
  EXPECT_GT(sigma, 0);
  EXPECT_LT(sigma, 1e-3);
  EXPECT_EQ(AlignedScale({src[0], src[1]}, {dst[0], dst[1]}, &sigma), 0) << "two points fix no scale";
}

// A camera flying along x over a fixed scene; each pair's current camera sees the scene at
// unit baseline. The estimator's baselines carry the difference of two correlated pose errors.
struct Flight {
  std::vector<std::vector<long long>> ids;
  std::vector<std::vector<Eigen::Vector3d>> unit_points;
  std::vector<double> true_baselines, estimator_baselines;
};

Flight SimulateFlight(int pairs, std::mt19937* random) {
  const std::vector<Eigen::Vector3d> scene = RandomPoints(3000, random);  // world, z down-ish depth
  std::normal_distribution<double> white(0, 1);
  // Gauss-Markov pose error, 2 cm, correlation 30 frames; the reference lags 25 frames.
  const int lag = 25;
  const double a = std::exp(-1.0 / 30), sigma = 0.02;
  std::vector<double> error(pairs + lag);
  error[0] = sigma * white(*random);
  for (std::size_t i = 1; i < error.size(); ++i) error[i] = a * error[i - 1] + sigma * std::sqrt(1 - a * a) * white(*random);
  Flight f;
  const double speed = 0.015;  // m per frame
  for (int k = 0; k < pairs; ++k) {
    const int current = k + lag;
    const double x = current * speed;
    const double baseline = lag * speed;
    std::vector<long long> ids;
    std::vector<Eigen::Vector3d> points;
    for (std::size_t j = 0; j < scene.size(); ++j) {
      const Eigen::Vector3d in_camera = scene[j] - Eigen::Vector3d(x - 2.0, 0, 0);
      if (std::fabs(in_camera.x()) > 1.5) continue;  // in view
      ids.push_back(static_cast<long long>(j));
      points.push_back(in_camera / baseline);
    }
    f.ids.push_back(ids);
    f.unit_points.push_back(points);
    f.true_baselines.push_back(baseline);
    f.estimator_baselines.push_back(baseline + error[current] - error[current - lag]);
  }
  return f;
}

double MedianAbsoluteError(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> e;
  for (std::size_t i = 0; i < a.size(); ++i) e.push_back(std::fabs(a[i] - b[i]));
  std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
  return e[e.size() / 2];
}

TEST(ScaleFilterTest, ChainedPairsBeatTheEstimatorsBaselines) {
  std::mt19937 random(11);
  const Flight f = SimulateFlight(300, &random);
  ScaleFilter filter(ScaleOptions{});
  std::vector<double> filtered;
  int chained = 0;
  for (std::size_t k = 0; k < f.ids.size(); ++k) {
    const ScaleEstimate e = filter.Update(f.ids[k], f.unit_points[k], f.estimator_baselines[k]);
    filtered.push_back(e.baseline_m);
    chained += e.chained;
    EXPECT_GT(e.relative_sigma, 0);
  }
  EXPECT_EQ(chained, static_cast<int>(f.ids.size()) - 1) << "every pair after the first is chained";
  const double raw = MedianAbsoluteError(f.estimator_baselines, f.true_baselines);
  const double smoothed = MedianAbsoluteError(filtered, f.true_baselines);
  EXPECT_LT(smoothed, 0.5 * raw) << "raw " << raw << " m, filtered " << smoothed << " m";
}

TEST(ScaleFilterTest, DisabledTakesTheEstimatorsBaseline) {
  std::mt19937 random(12);
  const Flight f = SimulateFlight(20, &random);
  ScaleOptions options;
  options.enabled = false;
  ScaleFilter filter(options);
  for (std::size_t k = 0; k < f.ids.size(); ++k) {
    const ScaleEstimate e = filter.Update(f.ids[k], f.unit_points[k], f.estimator_baselines[k]);
    EXPECT_NEAR(e.baseline_m, f.estimator_baselines[k], 1e-12);
    EXPECT_FALSE(e.chained);
  }
}

TEST(ScaleFilterTest, RestartsWithoutSharedTracksOrOnAWildBaseline) {
  std::mt19937 random(13);
  const Flight f = SimulateFlight(3, &random);
  ScaleFilter filter(ScaleOptions{});
  filter.Update(f.ids[0], f.unit_points[0], f.estimator_baselines[0]);
  // No id in common with the previous pair: a restart on the estimator's baseline.
  std::vector<long long> fresh = f.ids[1];
  for (long long& id : fresh) id += 1000000;
  ScaleEstimate e = filter.Update(fresh, f.unit_points[1], f.estimator_baselines[1]);
  EXPECT_FALSE(e.chained);
  EXPECT_EQ(e.shared_points, 0);
  EXPECT_DOUBLE_EQ(e.baseline_m, f.estimator_baselines[1]);
  // A baseline twice the prediction (a pose jump) is not averaged in: the chain restarts on it.
  e = filter.Update(fresh, f.unit_points[1], 2 * f.estimator_baselines[1]);
  EXPECT_FALSE(e.chained);
  EXPECT_DOUBLE_EQ(e.baseline_m, 2 * f.estimator_baselines[1]);
  filter.Reset();
  e = filter.Update(fresh, f.unit_points[1], f.estimator_baselines[1]);
  EXPECT_FALSE(e.chained);
}

}  // namespace
}  // namespace perch
