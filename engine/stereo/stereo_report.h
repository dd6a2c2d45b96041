// The stereo front end's part of a run's report (report.json `stereo`): counts and means over the
// run's pairs, and — with ground truth, filled in by the pipeline's StereoEvaluator — the
// measured errors (Sect. II-A's claims).
//
//   StereoTally tally;
//   for (each processed frame) tally.Add(pair);
//   StereoReport report;  tally.Summarise(&report);
//   ReportJson json = StereoReportJson(report);
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "engine/stereo/stereo_frontend.h"

namespace perch {

// Medians and counts of a run; NaN where there is nothing to measure (no ground truth, no pair).
struct StereoReport {
  std::string front_end;         // which ran: "video" or "photo_set" (FrontEndName)
  std::string front_end_reason;  // and why (ChooseFrontEnd)
  std::optional<SurveyReport> survey;  // a photo set's adjustment, when it ran
  int frames = 0;
  int pairs_used = 0;
  std::map<std::string, int> rejected;  // by stage: baseline, tracks, motion
  double valid_fraction = 0;            // textured pixels both views see that got a disparity
  double baseline_m_mean = 0;
  double reprojection_error_px_mean = 0;
  double row_offset_px_median = 0;  // the pairs' median vertical offset of inlier tracks after rectification
  double ground_scaled_share = 0;   // share of the pairs whose scale the ground measured too (ScaleFilter)
  int num_disparities_max = 0;      // the widest search range a pair used (StereoOptions)
  double fused_share = 0;           // of fused pairs' valid disparities, those earlier pairs filled (0 without)
  bool has_ground_truth = false;
  // |estimated - true depth| of every fourth triangulated point of each pair (evenly thinned
  // over the flight to at most 2^18 points: StereoEvaluator), median.
  double depth_error_median_m = 0;
  // The same after one global scale fit (every depth times global_depth_scale, the median ratio
  // of true to estimated depth): the shape's error apart from the scale's.
  double scale_free_depth_error_median_m = 0;
  double global_depth_scale = 0;
  double expected_depth_accuracy_m = 0;  // median z_acc the pair selection aimed for
  double rotation_error_deg_median = 0;  // image-based relative motion against the truth
  double translation_direction_error_deg_median = 0;
  double session_rotation_error_deg_median = 0;  // the session's own (estimator) poses
  double session_translation_direction_error_deg_median = 0;
  double baseline_error_median_m = 0;          // the (filtered) scale against the true baseline
  double session_baseline_error_median_m = 0;  // the estimator's baseline against the truth
};

// The counts and means of StereoReport, frame by frame.
class StereoTally {
 public:
  void Add(const StereoPair& pair);
  // Fills the counts and means (the truth's figures are the evaluator's).
  void Summarise(StereoReport* report) const;

 private:
  int frames_ = 0, pairs_ = 0, ground_scaled_ = 0, num_disparities_max_ = 0;
  long long valid_px_ = 0, fused_px_ = 0;
  std::map<std::string, int> rejected_;
  double baseline_sum_ = 0, reprojection_sum_ = 0;
  std::vector<double> row_offsets_px_;
};

nlohmann::ordered_json StereoReportJson(const StereoReport& report);

}  // namespace perch
