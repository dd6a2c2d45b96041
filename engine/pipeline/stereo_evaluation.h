// The stereo front end against a simulated session's ground truth (Sect. II-A's claims, issue 4):
// the depth of the triangulated points against the true depth of the reference frame, the share
// of textured pixels seen by both views that got a disparity, and the image-based relative
// motion (and, for comparison, the session's own noisy poses) against the true relative motion.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "engine/session/session.h"
#include "engine/stereo/stereo_frontend.h"
#include "engine/stereo/stereo_report.h"
#include "engine/session/ground_truth_images.h"

namespace perch {

class StereoEvaluator {
 public:
  // `num_disparities`: the matcher's search range; true matches outside it are not counted.
  // `truth`: the session's truth images, shared with the other evaluators of the run.
  StereoEvaluator(const Session& session, GroundTruthImages* truth, int num_disparities);
  void Add(const StereoPair& pair);
  void Summarise(StereoReport* report) const;

 private:
  const Session& session_;
  GroundTruthImages* truth_;
  int num_disparities_;
  std::vector<double> depth_errors_m_, accuracies_m_;
  std::vector<double> rotation_errors_deg_, direction_errors_deg_;
  std::vector<double> session_rotation_errors_deg_, session_direction_errors_deg_;
  std::vector<double> baseline_errors_m_, session_baseline_errors_m_;
  long long textured_seen_ = 0, textured_valid_ = 0;
};

}  // namespace perch
