#include "engine/stereo/stereo_report.h"

#include <algorithm>

#include "engine/core/json_number.h"
#include "engine/core/statistics.h"

namespace perch {

void StereoTally::Add(const StereoPair& pair) {
  ++frames_;
  if (!pair.valid) {
    ++rejected_[pair.reject_stage];
    return;
  }
  ++pairs_;
  ground_scaled_ += pair.scale.ground_tracks > 0;
  num_disparities_max_ = std::max(num_disparities_max_, pair.num_disparities);
  if (pair.timings.fuse_ms > 0) {  // fusion ran: its share of the pair's disparities
    valid_px_ += cv::countNonZero(pair.disparity);
    fused_px_ += pair.fused_px;
  }
  baseline_sum_ += pair.baseline_m;
  reprojection_sum_ += pair.motion.reprojection_error_px;
  if (std::isfinite(pair.row_offset_px_median)) row_offsets_px_.push_back(pair.row_offset_px_median);
}

void StereoTally::Summarise(StereoReport* report) const {
  report->frames = frames_;
  report->pairs_used = pairs_;
  report->rejected = rejected_;
  report->baseline_m_mean = pairs_ ? baseline_sum_ / pairs_ : std::nan("");
  report->reprojection_error_px_mean = pairs_ ? reprojection_sum_ / pairs_ : std::nan("");
  report->row_offset_px_median = Median(row_offsets_px_);
  report->ground_scaled_share = pairs_ ? static_cast<double>(ground_scaled_) / pairs_ : std::nan("");
  report->num_disparities_max = num_disparities_max_;
  report->fused_share = valid_px_ ? static_cast<double>(fused_px_) / valid_px_ : pairs_ ? 0.0 : std::nan("");
}

ReportJson StereoReportJson(const StereoReport& s) {
  ReportJson stereo{{"front_end", {{"name", s.front_end}, {"reason", s.front_end_reason}}},
                    {"frames", s.frames},
                    {"pairs_used", s.pairs_used},
                    {"pairs_rejected", ReportJson(s.rejected)},
                    {"valid_fraction", JsonNumber(s.has_ground_truth ? s.valid_fraction : std::nan(""))},
                    {"baseline_m_mean", JsonNumber(s.baseline_m_mean)},
                    {"reprojection_error_px_mean", JsonNumber(s.reprojection_error_px_mean)},
                    {"row_offset_px_median", JsonNumber(s.row_offset_px_median)},
                    {"ground_scaled_share", JsonNumber(s.ground_scaled_share)},
                    {"num_disparities_max", s.num_disparities_max},
                    {"fused_share", JsonNumber(s.fused_share)}};
  if (s.survey) {
    const SurveyReport& a = *s.survey;
    stereo["survey_adjustment"] = {
        {"photos", a.photos}, {"tracks", a.tracks}, {"observations_used", a.observations_used},
        {"observations_dropped", a.observations_dropped}, {"rms_px", JsonNumber(a.rms_px)},
        {"camera_moved_m", {{"median", JsonNumber(a.moved_median_m)}, {"max", JsonNumber(a.moved_max_m)}}},
        {"lens_estimated", a.lens_estimated},
        {"focal", {{"exif_px", JsonNumber(a.exif_focal_px)}, {"estimate_px", JsonNumber(a.free_focal_px)},
                   {"sigma_px", JsonNumber(a.free_focal_sigma_px)}, {"used_px", JsonNumber(a.focal_px)},
                   {"why", a.focal_why}}},
        {"k1", {{"estimate", JsonNumber(a.free_k1)}, {"sigma", JsonNumber(a.free_k1_sigma)},
                {"used", JsonNumber(a.k1)}, {"why", a.k1_why}}}};
  }
  if (s.has_ground_truth) {
    stereo["depth_error_median_m"] = JsonNumber(s.depth_error_median_m);
    stereo["scale_free_depth_error_median_m"] = JsonNumber(s.scale_free_depth_error_median_m);
    stereo["global_depth_scale"] = JsonNumber(s.global_depth_scale);
    stereo["expected_depth_accuracy_m"] = JsonNumber(s.expected_depth_accuracy_m);
    stereo["rotation_error_deg_median"] = JsonNumber(s.rotation_error_deg_median);
    stereo["translation_direction_error_deg_median"] = JsonNumber(s.translation_direction_error_deg_median);
    stereo["baseline_error_median_m"] = JsonNumber(s.baseline_error_median_m);
    stereo["session_poses"] = {
        {"rotation_error_deg_median", JsonNumber(s.session_rotation_error_deg_median)},
        {"translation_direction_error_deg_median", JsonNumber(s.session_translation_direction_error_deg_median)},
        {"baseline_error_median_m", JsonNumber(s.session_baseline_error_median_m)}};
  }
  return stereo;
}

}  // namespace perch
