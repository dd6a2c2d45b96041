// StereoFrontEnd's survey (photo sets with every photo at hand): the photos paired as they come,
// then one bundle adjustment of all of them (survey_adjustment.h), then each photo's pair
// densified with the adjusted poses and lens.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <unordered_map>

#include <opencv2/imgproc.hpp>

#include "engine/core/clock.h"
#include "engine/core/disjoint_sets.h"
#include "engine/core/statistics.h"
#include "engine/stereo/stereo_frontend.h"

namespace perch {
namespace {

// Midpoint of the closest approach of two rays (origins a, b; directions u, v); false when they
// are parallel or the point lies behind either.
bool Midpoint(const Eigen::Vector3d& a, const Eigen::Vector3d& u, const Eigen::Vector3d& b, const Eigen::Vector3d& v,
              Eigen::Vector3d* point) {
  const Eigen::Vector3d w = a - b;
  const double uu = u.dot(u), uv = u.dot(v), vv = v.dot(v), uw = u.dot(w), vw = v.dot(w);
  const double d = uu * vv - uv * uv;
  if (d < 1e-12 * uu * vv) return false;
  const double s = (uv * vw - vv * uw) / d, t = (uu * vw - uv * uw) / d;
  if (s <= 0 || t <= 0) return false;
  *point = 0.5 * (a + s * u + b + t * v);
  return true;
}

}  // namespace

const StereoFrontEnd::Entry* StereoFrontEnd::FindEntry(int index) const {
  for (const Entry& e : frames_) {
    if (e.index == index) return &e;
  }
  return nullptr;
}

void StereoFrontEnd::SurveyPhoto(int index, const cv::Mat& image, const Pose& world_from_camera) {
  StereoPair pair;
  pair.current = index;
  Entry entry = Prepare(index, image, world_from_camera, &pair.timings);
  // Every verified candidate constrains the adjustment; the most overlapping one is the pair
  // that gets densified, and gives the photo its attitude.
  bool first = true;
  for (const Entry* earlier : PhotoCandidates(entry, &pair)) {
    StereoPair trial = pair;
    if (!VerifyPhotoPair(*earlier, entry, &trial)) continue;
    SurveyPair verified{earlier->index, index, {}, {}};
    for (std::size_t i = 0; i < trial.reference_features.size(); ++i) {
      if (i < trial.motion.inlier_mask.size() && !trial.motion.inlier_mask[i]) continue;
      verified.reference_features.push_back(trial.reference_features[i]);
      verified.current_features.push_back(trial.current_features[i]);
    }
    survey_pairs_.push_back(std::move(verified));
    if (first) {
      entry.world_from_camera.rotation = (earlier->world_from_camera.rotation * trial.motion.rotation.conjugate()).normalized();
      survey_reference_[index] = earlier->index;
      first = false;
    }
  }
  Keep(std::move(entry));
}

SurveyProblem StereoFrontEnd::MakeSurveyProblem(const std::vector<const Entry*>& photos,
                                                const std::unordered_map<int, int>& camera_of) const {
  // Tracks: keypoints joined through the verified pairs' inliers.
  DisjointSets sets;
  std::unordered_map<long long, int> node_of;  // (camera << 32 | keypoint) -> node
  std::vector<std::pair<int, int>> node_key;   // node -> (camera, keypoint)
  auto node = [&](int camera, int keypoint) {
    const long long key = (static_cast<long long>(camera) << 32) | static_cast<unsigned>(keypoint);
    auto [it, added] = node_of.emplace(key, sets.count());
    if (added) {
      sets.Add(1);
      node_key.emplace_back(camera, keypoint);
    }
    return it->second;
  };
  for (const SurveyPair& p : survey_pairs_) {
    const int a = camera_of.at(p.reference), b = camera_of.at(p.current);
    for (std::size_t i = 0; i < p.reference_features.size(); ++i) {
      sets.Unite(node(a, p.reference_features[i]), node(b, p.current_features[i]));
    }
  }
  std::unordered_map<int, std::vector<int>> members;
  for (int n = 0; n < sets.count(); ++n) members[sets.Find(n)].push_back(n);
  SurveyProblem problem;
  for (const Entry* e : photos) {
    problem.prior.push_back(e->prior);
    problem.initial.push_back(e->world_from_camera);
  }
  problem.focal_px = K_(0, 0);
  problem.aspect = K_(1, 1) / K_(0, 0);
  problem.cx = K_(0, 2);
  problem.cy = K_(1, 2);
  const Eigen::Matrix3d k_inv = K_.inverse();
  auto pixel = [&](int n) { return photos[node_key[n].first]->features.points[node_key[n].second]; };
  auto ray = [&](int n) {
    const cv::Point2f px = pixel(n);
    return Eigen::Vector3d(photos[node_key[n].first]->world_from_camera.rotation * (k_inv * Eigen::Vector3d(px.x, px.y, 1)));
  };
  for (const auto& [root, nodes] : members) {
    std::vector<int> cameras;
    for (int n : nodes) cameras.push_back(node_key[n].first);
    std::sort(cameras.begin(), cameras.end());
    // A track that meets one photo twice joined two keypoints by a mismatch: left out.
    if (nodes.size() < 2 || std::adjacent_find(cameras.begin(), cameras.end()) != cameras.end()) continue;
    Eigen::Vector3d point;
    if (!Midpoint(photos[node_key[nodes[0]].first]->world_from_camera.translation, ray(nodes[0]),
                  photos[node_key[nodes[1]].first]->world_from_camera.translation, ray(nodes[1]), &point)) {
      continue;
    }
    const int id = static_cast<int>(problem.points.size());
    problem.points.push_back(point);
    for (int n : nodes) problem.observations.push_back({node_key[n].first, id, Eigen::Vector2d(pixel(n).x, pixel(n).y)});
  }
  return problem;
}

namespace {

// Which lens parameters a survey determines (SurveyReport's *_why), judged on the flight as the
// pose prior has it. A nadir block at one altitude images alike when f and every depth are
// scaled together, and when k1 and a curvature of the whole block trade (the photogrammetrists'
// doming: made-up photos through k1 = -0.05 gave -0.042 and a ground domed by a metre,
// PhotoSetTest), so both keep their priors unless the photos differ in altitude or look
// obliquely; k1 then also has to stand out of its own noise.
struct LensVerdict {
  bool focal_determined = true, k1_significant = true;
  std::string focal_why = "estimated from the matches", k1_why = "estimated from the matches";
};

LensVerdict JudgeLens(const SurveyProblem& problem, const SurveyResult& free, double ground_level_m,
                      double min_altitude_spread, double min_oblique_deg) {
  double lowest = 1e300, highest = -1e300, tilt_deg = 0;
  for (const Pose& p : problem.prior) {
    lowest = std::min(lowest, p.translation.z());
    highest = std::max(highest, p.translation.z());
    const double down = -(p.rotation * Eigen::Vector3d::UnitZ()).z();
    tilt_deg = std::max(tilt_deg, std::acos(std::clamp(down, -1.0, 1.0)) * 180 / M_PI);
  }
  const double altitude = 0.5 * (lowest + highest) - ground_level_m;
  const double spread = altitude > 0 ? (highest - lowest) / altitude : 0;
  LensVerdict v;
  char text[240];
  const bool geometry = spread >= min_altitude_spread || tilt_deg >= min_oblique_deg;
  std::snprintf(text, sizeof text, "the photos span %.1f %% of their altitude and look within %.1f deg of straight down",
                100 * spread, tilt_deg);
  const std::string flight = text;
  v.focal_determined = geometry;
  if (!v.focal_determined) v.focal_why = "EXIF's: " + flight + ", so f trades with the ground's distance";
  v.k1_significant = geometry && std::fabs(free.k1) > 3 * free.k1_sigma;
  if (!geometry) {
    v.k1_why = "0: " + flight + ", so k1 trades with a doming of the whole block";
  } else if (!v.k1_significant) {
    std::snprintf(text, sizeof text, "0: the estimate %.4f is within 3 sigma (%.4f) of no distortion", free.k1,
                  free.k1_sigma);
    v.k1_why = text;
  }
  return v;
}

}  // namespace

Status StereoFrontEnd::AdjustSurvey(bool estimate_lens, const SurveyAdjustmentOptions& options) {
  std::vector<const Entry*> photos;
  std::unordered_map<int, int> camera_of;  // session frame -> camera in the problem
  for (const Entry& e : frames_) {
    camera_of[e.index] = static_cast<int>(photos.size());
    photos.push_back(&e);
  }
  const SurveyProblem problem = MakeSurveyProblem(photos, camera_of);
  SurveyReport report;
  report.photos = static_cast<int>(photos.size());
  report.tracks = static_cast<int>(problem.points.size());
  report.lens_estimated = estimate_lens && !camera_.HasDistortion();  // else keypoints on undistorted photos
  const double to_session = static_cast<double>(full_width_) / camera_.width;
  report.exif_focal_px = problem.focal_px * to_session;
  auto fail = [this](const Status& status) {
    frames_.clear();
    survey_pairs_.clear();
    survey_reference_.clear();
    return status;
  };
  SurveyAdjustmentOptions o = options;
  if (!report.lens_estimated) {
    o.focal_prior_fraction = 1e-9;
    o.k1_prior_sigma = 1e-12;
  }
  StatusOr<SurveyResult> result = perch::AdjustSurvey(problem, o);
  if (!result.ok()) return fail(result.status());
  report.free_focal_px = result->focal_px * to_session;
  report.free_focal_sigma_px = result->focal_sigma_px * to_session;
  report.free_k1 = result->k1;
  report.free_k1_sigma = result->k1_sigma;
  if (report.lens_estimated) {
    const LensVerdict verdict = JudgeLens(problem, *result, mission_.ground_level_m, kFocalAltitudeSpread, kFocalObliqueDeg);
    report.focal_why = verdict.focal_why;
    report.k1_why = verdict.k1_why;
    if (!verdict.focal_determined) o.focal_prior_fraction = 1e-9;
    if (!verdict.k1_significant) o.k1_prior_sigma = 1e-12;
    if (!verdict.focal_determined || !verdict.k1_significant) {
      result = perch::AdjustSurvey(problem, o);  // again, with what is not determined held at its prior
      if (!result.ok()) return fail(result.status());
      if (!verdict.focal_determined) result->focal_px = problem.focal_px;  // what the solve held to 1e-9
      if (!verdict.k1_significant) result->k1 = 0;
    }
  } else {
    report.focal_why = report.k1_why = "the session's calibration";
  }
  report.focal_px = result->focal_px * to_session;
  report.k1 = result->k1;
  report.rms_px = result->rms_px;
  report.observations_used = result->observations_used;
  report.observations_dropped = result->observations_dropped;
  // The adjusted poses, and the lens.
  std::vector<double> moved;
  for (Entry& e : frames_) {
    e.world_from_camera = result->poses[camera_of.at(e.index)];
    moved.push_back((e.world_from_camera.translation - e.prior.translation).norm());
  }
  report.moved_max_m = *std::max_element(moved.begin(), moved.end());
  report.moved_median_m = Median(std::move(moved));
  if (report.lens_estimated) {
    camera_.fx = result->focal_px;
    camera_.fy = result->focal_px * problem.aspect;
    camera_.distortion = {result->k1, 0, 0, 0, 0};
    K_ = camera_.K();
    if (result->k1 != 0) {  // the photos are undistorted again with the lens found
      MakeUndistortMaps();
      for (Entry& e : frames_) cv::remap(e.working, e.undistorted, map_x_, map_y_, cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0);
    }
  }
  // A photo that paired with no earlier one (the first) is densified with the later photo it
  // verified best against, itself the reference.
  for (const SurveyPair& p : survey_pairs_) {
    if (!survey_reference_.count(p.reference)) survey_reference_[p.reference] = p.current;
  }
  survey_ = SurveySummary{std::move(report), std::move(*result)};
  adjusted_ = true;
  return Status::Ok();
}

bool StereoFrontEnd::SurveyIntensity(const Eigen::Vector3d& p, float* grey) const {
  if (!adjusted_) return false;
  const Entry* best = nullptr;
  Eigen::Vector2d best_pixel;
  double best_offset = 1e300;
  for (const Entry& e : frames_) {
    const Eigen::Vector3d in_camera = e.world_from_camera.Inverse() * p;
    if (in_camera.z() <= 0) continue;
    const Eigen::Vector3d h = K_ * in_camera;
    const Eigen::Vector2d pixel(h.x() / h.z(), h.y() / h.z());
    if (pixel.x() < 0 || pixel.y() < 0 || pixel.x() > camera_.width - 2 || pixel.y() > camera_.height - 2) continue;
    const double offset = (pixel - Eigen::Vector2d(K_(0, 2), K_(1, 2))).squaredNorm();
    if (offset < best_offset) {
      best_offset = offset;
      best = &e;
      best_pixel = pixel;
    }
  }
  if (!best) return false;
  const int u = static_cast<int>(best_pixel.x()), v = static_cast<int>(best_pixel.y());
  const double fu = best_pixel.x() - u, fv = best_pixel.y() - v;
  const cv::Mat& image = best->undistorted;
  auto at = [&](int du, int dv) { return static_cast<double>(image.at<uint8_t>(v + dv, u + du)); };
  *grey = static_cast<float>((1 - fv) * ((1 - fu) * at(0, 0) + fu * at(1, 0)) + fv * ((1 - fu) * at(0, 1) + fu * at(1, 1)));
  return true;
}

StereoFrontEnd::PendingPair StereoFrontEnd::SurveyedPair(int index) {
  PendingPair pending;
  StereoPair& pair = pending.pair;
  pair.current = index;
  const Entry* current = FindEntry(index);
  const Entry* reference = FindEntry(survey_reference_.at(index));
  if (!current || !reference) {
    pair.reject_reason = "the survey's photo left the frame list";
    pair.reject_stage = "baseline";
    return pending;
  }
  auto start = std::chrono::steady_clock::now();
  SetPairTargets(current->world_from_camera, &pair);
  pair.reference = reference->index;
  // The motion from the adjusted poses: X_cur = R_cw R_wr X_ref + R_cw (c_ref - c_cur).
  const Pose& wr = reference->world_from_camera;
  const Pose& wc = current->world_from_camera;
  pair.motion.rotation = (wc.rotation.conjugate() * wr.rotation).normalized();
  pair.motion.translation = wc.rotation.conjugate() * (wr.translation - wc.translation);
  pair.baseline_m = pair.motion.translation.norm();
  pair.estimator_baseline_m = (current->prior.translation - reference->prior.translation).norm();
  // The pair's inlier keypoints, through the lens the adjustment found (camera_ now holds it). A
  // calibrated lens's keypoints were found on photos already undistorted: nothing to undo.
  const bool through_lens = survey_->report.lens_estimated && survey_->report.k1 != 0;
  auto ideal = [&](const cv::Point2f& seen) {
    if (!through_lens) return seen;
    const Eigen::Vector3d ray = camera_.Unproject(Eigen::Vector2d(seen.x, seen.y));
    const Eigen::Vector3d p = K_ * (ray / ray.z());
    return cv::Point2f(static_cast<float>(p.x()), static_cast<float>(p.y()));
  };
  for (const SurveyPair& p : survey_pairs_) {
    const bool forward = p.reference == reference->index && p.current == index;
    if (!forward && !(p.reference == index && p.current == reference->index)) continue;
    pair.reference_features = forward ? p.reference_features : p.current_features;
    pair.current_features = forward ? p.current_features : p.reference_features;
    for (std::size_t i = 0; i < pair.reference_features.size(); ++i) {
      pair.reference_points.push_back(ideal(reference->features.points[pair.reference_features[i]]));
      pair.current_points.push_back(ideal(current->features.points[pair.current_features[i]]));
    }
    break;
  }
  pair.shared_tracks = static_cast<int>(pair.current_points.size());
  pair.track_ids.assign(pair.reference_features.begin(), pair.reference_features.end());
  pair.motion.inlier_mask.assign(pair.current_points.size(), 1);
  pair.motion.inliers = pair.shared_tracks;
  std::vector<Eigen::Vector3d> points;
  pair.motion.reprojection_error_px = MeanReprojectionError(pair.reference_points, pair.current_points, K_,
                                                            pair.motion.rotation, pair.motion.translation, {}, &points);
  for (const Eigen::Vector3d& X : points) {
    pair.motion.unit_points.push_back(X / pair.baseline_m);
    if (std::isfinite(X.z())) pair.track_depths_m.push_back(X.z());
  }
  pair.timings.motion_ms = MillisecondsSince(start);
  Defer(*reference, *current, &pending);
  UpdateRelief(pair);
  return pending;
}

}  // namespace perch
