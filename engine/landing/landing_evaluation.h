// Landing maps against a simulated session's ground truth, as in the paper's Table II (Sect. V-B):
//
//   visible     a valid stereo pair (enough baseline, at least min_shared_tracks matches) whose
//               disparity image holds the target: every truly safe pixel of the reference frame
//               (its safe mask touching no image border) inside the part of the rectified view the
//               current view also sees — or, for a target larger than the view (a building's roof
//               seen from a few metres), truly safe pixels over at least large_target_view_fraction
//               of that part
//   successful  a visible frame with at least one safe-labelled pixel on the rooftop (true height
//               at or above the cut-off) and none on the ground
//   fp_rate     safe-labelled valid pixels outside the true safe zone / valid pixels outside it
//   fn_rate     valid pixels inside the true safe zone not labelled safe / valid pixels inside it
//               (both over every visible frame, pooled: stricter than the paper's successful frames)
//   best point  |estimated - true height| of the highest-confidence safe pixel (the paper's Fig. 7)
// Truth is looked up per rectified pixel through the rectification and the camera model: the
// reference frame's safe mask, and its true depth moved to world heights by the true pose.
#pragma once

#include <array>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>
#include <opencv2/core.hpp>

#include "engine/landing/landing_map.h"
#include "engine/session/ground_truth_images.h"
#include "engine/session/session.h"

namespace perch {

struct LandingEvaluation {
  bool has_ground_truth = false;
  int frames_visible = 0;
  int frames_successful = 0;
  double success_rate = 0;  // fractions in [0, 1]; NaN with nothing to measure
  double fp_rate = 0;
  double fn_rate = 0;
  double best_point_height_error_m = 0;      // median over visible frames with a safe pixel
  double best_point_height_error_p90_m = 0;  // 90th percentile
  double depth_accuracy_m = 0;               // median z_acc of those frames, to compare with
  // Diagnosis of the FN rate: the share of the truly safe pixels the current view also sees that
  // have a disparity at all (missing data is never safe).
  double safe_zone_disparity_coverage = 0;
  // And where the rest goes: per LandingReason, the share of the valid pixels inside the true
  // safe zone that the map rejected for it (they sum to fn_rate).
  std::array<double, kLandingReasonCount> fn_causes{};
};

// fn_causes named as the reports write them (ReasonName), every reason but kSafe.
std::vector<std::pair<const char*, double>> NamedFnCauses(const LandingEvaluation& e);
// report.json's `evaluation` (and each row of table2.json): the figures above, fn_causes by name.
nlohmann::ordered_json LandingEvaluationJson(const LandingEvaluation& e);

class LandingEvaluator {
 public:
  // `ground_cutoff_m`: what separates rooftop from ground in the truth (the session's own);
  // `truth`: the session's truth images, shared with the other evaluators of the run.
  LandingEvaluator(const Session& session, GroundTruthImages* truth, double ground_cutoff_m,
                   double large_target_view_fraction = 0.2);
  void Add(const StereoPair& pair, const LandingMap& map);
  LandingEvaluation Summarise() const;

 private:
  struct Truth {
    cv::Mat safe;    // CV_8UC1, per rectified pixel: 1 truly safe, 0 not, 255 no truth
    cv::Mat height;  // CV_32FC1 true height above the ground, NaN where unknown
    cv::Mat disparity;  // CV_32FC1 the true point's disparity in the pair's rectified geometry
    bool target_touches_border = false;
    int safe_raw_pixels = 0;
  };
  Truth TruthInRectified(const StereoPair& pair);

  const Session& session_;
  GroundTruthImages* truth_;
  double ground_cutoff_m_, large_target_view_fraction_;
  int visible_ = 0, successful_ = 0;
  long long outside_valid_ = 0, outside_safe_labelled_ = 0, inside_valid_ = 0, inside_not_safe_ = 0;
  std::array<long long, kLandingReasonCount> inside_by_reason_{};
  long long safe_matchable_ = 0, safe_matchable_with_disparity_ = 0;
  std::vector<double> best_errors_m_, accuracies_m_;
};

}  // namespace perch
