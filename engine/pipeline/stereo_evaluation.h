// The stereo front end against a simulated session's ground truth (Sect. II-A's claims, issue 4):
// the depth of the triangulated points against the true depth of the reference frame, the share
// of textured pixels seen by both views that got a disparity, and the image-based relative
// motion (and, for comparison, the session's own noisy poses) against the true relative motion.
#pragma once

#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/core/statistics.h"
#include "engine/session/session.h"
#include "engine/stereo/stereo_frontend.h"
#include "engine/stereo/stereo_report.h"
#include "engine/session/ground_truth_images.h"

namespace perch {

class StereoEvaluator {
 public:
  // `truth`: the session's truth images, shared with the other evaluators of the run. True
  // matches outside a pair's search range (StereoPair::num_disparities) are not counted.
  StereoEvaluator(const Session& session, GroundTruthImages* truth);
  void Add(const StereoPair& pair);
  void Summarise(StereoReport* report) const;

 private:
  const Session& session_;
  GroundTruthImages* truth_;
  std::vector<double> accuracies_m_;
  // (estimated, true) depth of every fourth triangulated point of a pair, thinned evenly over
  // the flight beyond kMaxDepthSamples (2 MB): the three depth medians come from it. A median of
  // n samples is off by about 1.25 / sqrt(n) of the errors' spread: 0.25 % here, a twentieth of
  // a millimetre for the centimetre errors the report gives to a tenth.
  static constexpr std::size_t kMaxDepthSamples = std::size_t{1} << 18;
  EvenSample<std::pair<float, float>> depth_samples_m_{kMaxDepthSamples};
  std::vector<double> rotation_errors_deg_, direction_errors_deg_;
  std::vector<double> session_rotation_errors_deg_, session_direction_errors_deg_;
  std::vector<double> baseline_errors_m_, session_baseline_errors_m_;
  long long textured_seen_ = 0, textured_valid_ = 0;
};

}  // namespace perch
