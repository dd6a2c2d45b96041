// The metric scale of motion stereo (Sect. II-A: "the translation vector is then scaled by the
// real-world baseline"), filtered over the pair sequence.
//
// One pair's baseline from the estimator carries the difference of two pose errors: a few
// centimetres on a baseline of a few decimetres, which scales every depth of the pair by the
// same few per cent. But consecutive pairs see the same tracked features, so their scales are
// tied together far more tightly by the images than by the estimator: aligning the previous
// pair's metric sparse structure with the current pair's unit-baseline structure (a similarity,
// Umeyama 1991) predicts the current baseline. A Kalman filter on the log of the scale fuses that
// prediction with the estimator's baseline; averaging the estimator's baselines along the chain
// telescopes their errors (the error of each baseline is a difference of two pose errors), so
// the filtered scale is much better than any single baseline.
//
// Only when the estimator's errors are independent from pair to pair, though: they are
// correlated over about a second (an EKF's, the simulator's Gauss-Markov ones), and pairs a
// frame apart share nearly all of them, so a short flight averages few. The ground gives a
// second metric measurement every pair: the ground's tracks lie the camera's height above the
// mission's ground level below it, along the world's down, whatever the camera's tilt; in
// unit-baseline units their distance there is that height over the baseline. Against a height
// error of a couple of centimetres this measures the scale to about 1 % at 2 m, where one
// baseline of 0.3 m measures it to 9 % (issue 20: the depth error on 120-frame box flights).
// The ground's tracks are the farthest band that holds a share of them (a roof filling the view
// is a band too: its measurement, off by the roof's height, fails the filter's gate).
//
//   ScaleFilter filter(ScaleOptions{});
//   double b = filter.Update(ids, unit_points_current, estimator_baseline_m);  // metres
#pragma once

#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "engine/core/options.h"

namespace perch {

struct ScaleOptions {
  bool enabled = true;                // false: every pair takes the estimator's baseline (the paper)
  double baseline_sigma_m = 0.02;     // 1-sigma error of one estimator baseline
  double drift_per_pair = 0.0005;     // relative scale error one alignment adds (1 sigma)
  int min_shared_points = 20;         // fewer shared tracks: the chain restarts
  double reset_sigmas = 5;            // an estimator baseline this far off the prediction restarts it
  bool ground = true;                 // measure the scale on the ground too
  double altitude_sigma_m = 0.02;     // 1-sigma error of the estimator's height above the ground level
  double ground_band = 0.03;          // the ground's tracks lie within this share of one distance below the camera
  double ground_min_share = 0.15;     // and are at least this share of the pair's tracks

  void VisitFields(OptionsVisitor& v);
  bool Check(std::string* error) const { return CheckFieldSpecs(*this, error); }
};

struct ScaleEstimate {
  double baseline_m = 0;          // the filtered baseline the pair is scaled by
  double relative_sigma = 0;      // its 1-sigma relative error, as the filter sees it
  bool chained = false;           // predicted from the previous pair (else a restart)
  int shared_points = 0;          // tracks the alignment used
  int ground_tracks = 0;          // tracks the ground measurement used (0: none made or it failed the gate)
};

// Where the ground is from the current camera: the world's down in its frame, and the
// estimator's height of the camera above the mission's ground level (m).
struct GroundView {
  Eigen::Vector3d down_in_camera = Eigen::Vector3d::UnitZ();
  double altitude_m = 0;
};

// The baseline the ground gives: `unit_points` (a pair's tracks at unit baseline in the current
// camera) whose distance along `ground.down_in_camera` is the farthest that ground_min_share
// of them share within ground_band, their median distance scaled to ground.altitude_m. 0 when
// no band holds enough tracks; `tracks` gets the band's size.
double GroundBaseline(const std::vector<Eigen::Vector3d>& unit_points, const GroundView& ground,
                      const ScaleOptions& options, int* tracks);

// Similarity alignment dst ~ s R src + t of corresponding points, robust to a few outliers
// (one pass, then again without the points whose residual exceeds 3x the median). Returns the
// scale s and, in `relative_sigma`, its standard error; 0 when there are fewer than 3 points.
double AlignedScale(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst,
                    double* relative_sigma);

class ScaleFilter {
 public:
  explicit ScaleFilter(const ScaleOptions& options) : options_(options) {}
  // `ids`, `unit_points`: the pair's inlier tracks triangulated in the current camera at unit
  // baseline; `estimator_baseline_m`: |c_current - c_reference| from the estimator's poses.
  // `ground`: where the ground is (null: no ground measurement).
  ScaleEstimate Update(const std::vector<long long>& ids, const std::vector<Eigen::Vector3d>& unit_points,
                       double estimator_baseline_m, const GroundView* ground = nullptr);
  // Forget the chain (after a gap in the pair sequence, or a new session).
  void Reset();

 private:
  ScaleOptions options_;
  std::unordered_map<long long, Eigen::Vector3d> previous_points_;  // metric, the last pair's current camera
  double log_scale_ = 0, variance_ = 0;
  bool have_previous_ = false;
};

}  // namespace perch
