// StereoFrontEnd's photo-set part (photo_set.h): preparing a photo, choosing and verifying its
// reference, and sizing the search from the matches.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "engine/core/clock.h"
#include "engine/stereo/stereo_frontend.h"

namespace perch {
void StereoFrontEnd::PreparePhoto(const cv::Mat& image, Entry* entry, StereoTimings* timings) const {
  auto start = std::chrono::steady_clock::now();
  cv::Mat working = image;
  if (image.cols != camera_.width || image.rows != camera_.height) {
    cv::resize(image, working, cv::Size(camera_.width, camera_.height), 0, 0, cv::INTER_AREA);
  } else {
    working = image.clone();  // the frame list outlives the caller's buffer
  }
  entry->working = working;
  if (map_x_.empty()) entry->undistorted = working;
  else cv::remap(working, entry->undistorted, map_x_, map_y_, cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0);
  timings->undistort_ms = MillisecondsSince(start);
  start = std::chrono::steady_clock::now();
  entry->features = DetectPhotoFeatures(entry->undistorted, options_.photo_set.max_features);
  timings->track_ms = MillisecondsSince(start);
}

// Like AcceptMotion, but the prior's direction is compared in the reference camera, whose
// attitude is the images' once it has been paired itself: a survey's attitude prior can be
// wrong by far more than its positions (Brighton Beach's second line reports the gimbal turned
// by 180 degrees, the images show it kept its heading), and only the GPS baseline is trusted.
bool StereoFrontEnd::AcceptPhotoMotion(const StatusOr<RelativeMotion>& motion, const Entry& reference,
                                       const Pose& world_from_current, StereoPair* pair) const {
  if (!motion.ok()) return AcceptMotion(motion, reference.world_from_camera, world_from_current, pair);  // says why
  const Eigen::Vector3d prior =
      reference.world_from_camera.rotation.inverse() * (world_from_current.translation - reference.world_from_camera.translation);
  const Eigen::Vector3d image = -(motion->rotation.inverse() * motion->translation);  // current's centre, reference frame
  const double cosine = prior.dot(image) / (prior.norm() * image.norm());
  const double angle_deg = std::acos(std::clamp(cosine, -1.0, 1.0)) * 180.0 / M_PI;
  if (options_.motion.max_prior_angle_deg > 0 && angle_deg > options_.motion.max_prior_angle_deg) {
    char text[160];
    std::snprintf(text, sizeof text, "baseline %.0f deg from the GPS baseline's direction in photo %d (at most %.0f deg)",
                  angle_deg, reference.index, options_.motion.max_prior_angle_deg);
    pair->reject_reason = text;
    pair->reject_stage = "motion";
    return false;
  }
  pair->motion = *motion;
  return true;
}

std::vector<const StereoFrontEnd::Entry*> StereoFrontEnd::PhotoCandidates(const Entry& current,
                                                                           StereoPair* pair) const {
  const PhotoSetOptions& o = options_.photo_set;
  const Pose& world_from_current = current.world_from_camera;
  SetPairTargets(world_from_current, pair);
  // The pose prior's candidates: far enough apart for z_acc, seeing enough of the same ground.
  std::vector<std::pair<double, const Entry*>> candidates;
  double longest = 0, widest = 0;
  for (const Entry& earlier : frames_) {
    if (earlier.index == current.index) continue;
    const double baseline = (earlier.world_from_camera.translation - world_from_current.translation).norm();
    const double overlap = FootprintOverlap(world_from_current, earlier.world_from_camera, K_, camera_.width,
                                            camera_.height, mission_.ground_level_m);
    longest = std::max(longest, baseline);
    widest = std::max(widest, overlap);
    if (baseline >= pair->required_baseline_m && overlap >= o.min_overlap) candidates.emplace_back(overlap, &earlier);
  }
  if (candidates.empty()) {
    char text[200];
    std::snprintf(text, sizeof text,
                  "no earlier photo %.2f m away (%.2f m at most) that sees %.0f %% of this one's ground (%.0f %% at most)",
                  pair->required_baseline_m, longest, 100 * o.min_overlap, 100 * widest);
    pair->reject_reason = text;
    pair->reject_stage = longest < pair->required_baseline_m ? "baseline" : "overlap";
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  if (static_cast<int>(candidates.size()) > o.max_candidates) candidates.resize(o.max_candidates);
  std::vector<const Entry*> out;
  for (const auto& c : candidates) out.push_back(c.second);
  return out;
}

bool StereoFrontEnd::VerifyPhotoPair(const Entry& earlier, const Entry& current, StereoPair* pair) const {
  auto start = std::chrono::steady_clock::now();
  pair->reference = earlier.index;
  pair->estimator_baseline_m = pair->baseline_m =
      (earlier.world_from_camera.translation - current.world_from_camera.translation).norm();
  MatchPhotoFeatures(earlier.features, current.features, options_.photo_set.ratio_test, &pair->reference_points,
                     &pair->current_points, &pair->reference_features, &pair->current_features);
  pair->shared_tracks = static_cast<int>(pair->current_points.size());
  pair->track_ids.assign(pair->reference_features.begin(), pair->reference_features.end());
  pair->timings.select_ms += MillisecondsSince(start);
  if (pair->shared_tracks < options_.min_shared_tracks) {
    pair->reject_reason = std::to_string(pair->shared_tracks) + " matches with photo " + std::to_string(earlier.index) +
                          ", fewer than " + std::to_string(options_.min_shared_tracks);
    pair->reject_stage = "tracks";
    return false;
  }
  start = std::chrono::steady_clock::now();
  auto motion = photo_motion_.Estimate(pair->reference_points, pair->current_points, K_, pair->baseline_m);
  pair->timings.motion_ms += MillisecondsSince(start);
  if (!AcceptPhotoMotion(motion, earlier, current.world_from_camera, pair)) return false;
  pair->reject_reason.clear();
  pair->reject_stage.clear();
  return true;
}

bool StereoFrontEnd::SelectPhotoReference(const Entry& current, StereoPair* pair, const Entry** reference) const {
  for (const Entry* earlier : PhotoCandidates(current, pair)) {
    if (!VerifyPhotoPair(*earlier, current, pair)) continue;
    *reference = earlier;
    return true;
  }
  return false;
}

// The search runs from the ground's disparity (GroundMinDisparity), or the farthest matches'
// if they lie further (the ground level is the mission's guess), to where the nearest matches
// use nearest_surface_range_fraction of it: a photo pair's baseline is what the survey flew,
// so the range follows the scene rather than the baseline following the range.
void StereoFrontEnd::PhotoSearchRange(StereoPair* pair) const {
  const int configured = options_.matcher.num_disparities;
  std::vector<double> depths = pair->track_depths_m;
  if (depths.size() < 3) {
    pair->num_disparities = std::max(configured, pair->min_disparity_px + configured);
    return;
  }
  std::sort(depths.begin(), depths.end());
  const double f_b = pair->K_rect(0, 0) * pair->baseline_m;
  const double farthest_px = f_b / depths[depths.size() - 3];
  const double nearest_px = f_b / depths[2];
  pair->min_disparity_px =
      std::min(pair->min_disparity_px, static_cast<int>(std::floor(options_.ground_disparity_fraction * farthest_px)));
  const int needed = 16 * static_cast<int>(std::ceil(nearest_px / options_.nearest_surface_range_fraction / 16));
  pair->num_disparities = std::clamp(std::max(needed, pair->min_disparity_px + 16), 16, kMaxSearchRange);
}

}  // namespace perch
