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

// The ground measures the scale where the correlated baseline errors cannot: a flight over a
// floor 2 m below with a roof 0.5 m high under a third of the tracks, the estimator's height
// off by a Gauss-Markov error of 2 cm like its positions. With the ground the median baseline
// error falls to under a third of what the chain alone gives.
TEST(ScaleFilterTest, TheGroundBeatsCorrelatedBaselineErrors) {
  std::mt19937 random(21);
  std::uniform_real_distribution<double> lateral(-2, 2);
  std::vector<Eigen::Vector3d> scene;
  for (int i = 0; i < 3000; ++i) scene.emplace_back(lateral(random), lateral(random), i % 3 ? 2.0 : 1.5);
  std::normal_distribution<double> white(0, 1);
  const int lag = 25, pairs = 120;
  const double a = std::exp(-1.0 / 30), sigma = 0.02, speed = 0.015;
  auto gauss_markov = [&](int n) {
    std::vector<double> e(n);
    e[0] = sigma * white(random);
    for (int i = 1; i < n; ++i) e[i] = a * e[i - 1] + sigma * std::sqrt(1 - a * a) * white(random);
    return e;
  };
  const std::vector<double> along = gauss_markov(pairs + lag), height = gauss_markov(pairs + lag);
  ScaleOptions with_ground, without;
  without.ground = false;
  ScaleFilter a_filter(with_ground), b_filter(without);
  std::vector<double> truth, grounded, chained;
  int measured = 0;
  for (int k = 0; k < pairs; ++k) {
    const int current = k + lag;
    const double x = current * speed, baseline = lag * speed;
    std::vector<long long> ids;
    std::vector<Eigen::Vector3d> points;
    for (std::size_t j = 0; j < scene.size(); ++j) {
      const Eigen::Vector3d in_camera = scene[j] - Eigen::Vector3d(x - 2.0, 0, 0);
      if (std::fabs(in_camera.x()) > 1.5) continue;
      ids.push_back(static_cast<long long>(j));
      points.push_back(in_camera / baseline);
    }
    const double estimator_baseline = baseline + along[current] - along[current - lag];
    GroundView ground;
    ground.altitude_m = 2.0 + height[current];
    const ScaleEstimate e = a_filter.Update(ids, points, estimator_baseline, &ground);
    measured += e.ground_tracks > 0;
    grounded.push_back(e.baseline_m);
    chained.push_back(b_filter.Update(ids, points, estimator_baseline, &ground).baseline_m);
    truth.push_back(baseline);
  }
  EXPECT_EQ(measured, pairs) << "the floor is in view throughout";
  const double with = MedianAbsoluteError(grounded, truth), alone = MedianAbsoluteError(chained, truth);
  EXPECT_LT(with, alone / 3) << "with the ground " << with << " m, the chain alone " << alone << " m";
}

// A roof filling the view is the farthest band too; its measurement is off by the roof's height
// and fails the gate, so the scale stays the chain's.
TEST(ScaleFilterTest, ARoofFillingTheViewIsNotTakenForTheGround) {
  std::mt19937 random(22);
  std::uniform_real_distribution<double> lateral(-1, 1);
  std::vector<long long> ids;
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 400; ++i) {
    ids.push_back(i);
    points.emplace_back(lateral(random) / 0.4, lateral(random) / 0.4, 1.0 / 0.4);  // a roof 1 m below, baseline 0.4 m
  }
  GroundView ground;
  ground.altitude_m = 2.0;  // the ground is 2 m below
  int tracks = 0;
  EXPECT_NEAR(GroundBaseline(points, ground, ScaleOptions{}, &tracks), 0.8, 1e-9) << "the band it would take";
  EXPECT_EQ(tracks, 400);
  ScaleFilter filter(ScaleOptions{});
  const ScaleEstimate e = filter.Update(ids, points, 0.41, &ground);
  EXPECT_EQ(e.ground_tracks, 0);
  EXPECT_NEAR(e.baseline_m, 0.41, 1e-12);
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
