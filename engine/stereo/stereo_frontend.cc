#include "engine/stereo/stereo_frontend.h"

#include <chrono>
#include <cmath>
#include <algorithm>
#include <cstdio>

#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/core/clock.h"
#include "engine/core/statistics.h"

namespace perch {
namespace {

std::string Format(const char* format, double a, double b) {
  char text[128];
  std::snprintf(text, sizeof text, format, a, b);
  return text;
}

// The nearest surface the pair's sparse inlier tracks show: the third-nearest track's depth (m;
// a small roof holds only a few per cent of them, and one stray track does not decide). The
// caller makes sure there are at least three.
double NearestTrackDepth(const StereoPair& pair) {
  std::vector<double> depths = pair.track_depths_m;
  std::nth_element(depths.begin(), depths.begin() + 2, depths.end());
  return depths[2];
}

// The angle between the image-based translation (cur_from_ref) and the pose prior's, degrees.
double PriorTranslationAngleDeg(const Pose& world_from_reference, const Pose& world_from_current,
                                const Eigen::Vector3d& image_translation) {
  const Eigen::Vector3d prior = (world_from_current.Inverse() * world_from_reference).translation;
  const double norms = prior.norm() * image_translation.norm();
  if (!(norms > 0)) return 0;
  return std::acos(std::clamp(prior.dot(image_translation) / norms, -1.0, 1.0)) * 180.0 / M_PI;
}

}  // namespace

void StereoOptions::VisitFields(OptionsVisitor& v) {
  v.Field("front_end", front_end,
          FieldSpec::OneOf("video (tracked corners, frame to frame), photo_set (matched photos the pose prior pairs) or auto (by the frames' spacing)",
                           {"auto", "video", "photo_set"}));
  v.Field("frame_list_length", frame_list_length, {"", "Frames kept in the frame list (the time window)", 2, 10000});
  v.Field("initial_relief_fraction", initial_relief_fraction,
          {"", "Nearest surface's height over the altitude assumed before the first pair (automatic z_acc)", 0, 0.9});
  v.Field("nearest_surface_range_fraction", nearest_surface_range_fraction,
          {"", "Automatic z_acc: the share of the disparity range the nearest surface may use (the rest is margin for surfaces not yet measured)", 0.1, 1});
  v.Field("ground_disparity_fraction", ground_disparity_fraction,
          {"", "The matcher searches from this share of the ground plane's lowest disparity (surfaces up to 1/share as far as the ground are found); 0: from 0", 0, 1});
  v.Field("disparity_resolution_px", disparity_resolution_px, {"px", "Disparity step in z_acc = h^2 dd / (f b)", 0.01, 10});
  v.Field("min_shared_tracks", min_shared_tracks, {"", "Tracks the reference must share with the current frame", 8, 100000});
  v.Field("disparity_sigma_px", disparity_sigma_px, {"px", "Matching noise behind each point's depth sigma", 0.01, 10});
  v.Field("point_stride_px", point_stride_px, {"px", "Triangulate every n-th pixel in x and y", 1, 64});
  v.Field("cloud_voxel_m", cloud_voxel_m, {"m", "Voxel size of the accumulated point cloud", 0.001, 10});
  v.Field("fused_pairs", fused_pairs,
          {"", "Earlier pairs whose disparities fill the holes of the current pair (before the edge guard); 0: none", 0, 8});
  v.Section("tracker", "Feature tracking (Shi-Tomasi corners, pyramidal Lucas-Kanade)", VisitSection(tracker));
  v.Section("motion", "Image-based relative motion and its reprojection-error gate", VisitSection(motion));
  v.Section("scale", "The metric scale, filtered along the pair sequence", VisitSection(scale));
  v.Section("matcher", "SAD block matching on the rectified pair", VisitSection(matcher));
  v.Section("photo_set", "The front end for survey photos metres apart", VisitSection(photo_set));
}

bool StereoOptions::Check(std::string* error) const {
  if (!CheckFieldSpecs(*this, error)) return false;
  std::string e;
  if (!matcher.Check(&e)) {
    *error = "matcher." + e;
    return false;
  }
  if (!photo_set.Check(&e)) {
    *error = "photo_set." + e;
    return false;
  }
  return true;
}

double StereoOptions::DepthAccuracyAt(double target_m, double altitude_m, double relief_fraction) const {
  if (target_m > 0) return target_m;
  const double ground_disparity_px = nearest_surface_range_fraction * matcher.num_disparities * (1.0 - relief_fraction);
  return std::max(altitude_m, 0.1) * disparity_resolution_px / ground_disparity_px;
}

double StereoOptions::MinimumBaselineM(double altitude_m, double focal_px, double depth_accuracy_m) const {
  return altitude_m * altitude_m * disparity_resolution_px / (focal_px * depth_accuracy_m);
}

namespace {

// The camera a front end of `kind` works with: a photo set's at its working width.
CameraModel WorkingCamera(const CameraModel& camera, FrontEndKind kind, const PhotoSetOptions& photo_set) {
  if (kind != FrontEndKind::kPhotoSet || camera.width <= photo_set.working_width_px) return camera;
  const int width = photo_set.working_width_px;
  const int height = std::max(1, static_cast<int>(std::lround(static_cast<double>(camera.height) * width / camera.width)));
  return ResizedCamera(camera, width, height);
}

MotionOptions PhotoMotionOptions(const StereoOptions& options) {
  MotionOptions motion = options.motion;
  motion.max_reprojection_error_px = options.photo_set.max_reprojection_error_px;
  return motion;
}

}  // namespace

StereoFrontEnd::StereoFrontEnd(const CameraModel& camera, const StereoOptions& options, const MissionOptions& mission,
                               FrontEndKind kind)
    : kind_(kind), camera_(WorkingCamera(camera, kind, options.photo_set)), options_(options), mission_(mission),
      K_(camera_.K()), tracker_(options.tracker), motion_(options.motion),
      photo_motion_(PhotoMotionOptions(options)), scale_(options.scale), fusion_(options.fused_pairs),
      relief_fraction_(options.initial_relief_fraction), full_width_(camera.width) {
  MakeUndistortMaps();
}

void StereoFrontEnd::MakeUndistortMaps() {
  map_x_.release();
  map_y_.release();
  if (!camera_.HasDistortion()) return;
  std::vector<float> mx, my;
  camera_.UndistortMaps(&mx, &my);
  map_x_ = cv::Mat(camera_.height, camera_.width, CV_32FC1, mx.data()).clone();
  map_y_ = cv::Mat(camera_.height, camera_.width, CV_32FC1, my.data()).clone();
}

void StereoFrontEnd::SetPairTargets(const Pose& world_from_current, StereoPair* pair) const {
  pair->altitude_m = world_from_current.translation.z() - mission_.ground_level_m;
  pair->expected_depth_accuracy_m = options_.DepthAccuracyAt(mission_.depth_accuracy_m, pair->altitude_m, relief_fraction_);
  pair->required_baseline_m = options_.MinimumBaselineM(pair->altitude_m, K_(0, 0), pair->expected_depth_accuracy_m);
}

StereoFrontEnd::Entry StereoFrontEnd::Prepare(int index, const cv::Mat& image, const Pose& world_from_camera,
                                              StereoTimings* timings) {
  auto start = std::chrono::steady_clock::now();
  Entry entry{index, world_from_camera, {}, {}, {}, {}, world_from_camera};
  if (kind_ == FrontEndKind::kPhotoSet) {
    PreparePhoto(image, &entry, timings);
    return entry;
  }
  // The frame list outlives the caller's buffer, which a camera (or the simulator's renderer)
  // fills again with the next frame: keep a copy, never a view of it.
  if (map_x_.empty()) entry.undistorted = image.clone();
  else cv::remap(image, entry.undistorted, map_x_, map_y_, cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0);
  timings->undistort_ms = MillisecondsSince(start);
  start = std::chrono::steady_clock::now();
  entry.tracks = tracker_.Track(entry.undistorted);
  timings->track_ms = MillisecondsSince(start);
  return entry;
}

void StereoFrontEnd::Keep(Entry entry) {
  frames_.push_back(std::move(entry));
  while (static_cast<int>(frames_.size()) > options_.frame_list_length) frames_.pop_front();
}

StereoPair StereoFrontEnd::Process(int index, const cv::Mat& image, const Pose& world_from_camera) {
  PendingPair pending = Track(index, image, world_from_camera);
  Densify(&pending);
  return std::move(pending.pair);
}

void StereoFrontEnd::Remember(int index, const cv::Mat& image, const Pose& world_from_camera) {
  PendingPair pending = Track(index, image, world_from_camera, /*dense=*/false);
  pending.densify = false;
  Densify(&pending);
}

void StereoFrontEnd::Defer(const Entry& reference, const Entry& current, PendingPair* pending) {
  pending->densify = true;
  pending->reference_image = reference.undistorted;
  pending->current_image = current.undistorted;
  pending->pair.world_from_reference = reference.world_from_camera;
}

StereoFrontEnd::PendingPair StereoFrontEnd::Track(int index, const cv::Mat& image, const Pose& world_from_camera,
                                                  bool dense) {
  PendingPair pending = surveyed(index) ? SurveyedPair(index) : TrackFrame(index, image, world_from_camera);
  // The warp needs only the motion: done here, it leaves the dense part (another thread's, when
  // the stages are pipelined) the matching alone.
  if (pending.densify && dense) RectifyPending(&pending);
  return pending;
}

void StereoFrontEnd::RectifyPending(PendingPair* pending) const {
  const auto start = std::chrono::steady_clock::now();
  Rectify(pending->reference_image, pending->current_image, &pending->pair);
  pending->pair.timings.rectify_ms = MillisecondsSince(start);
  pending->rectified = true;
  pending->reference_image.release();
  pending->current_image.release();
}

StereoFrontEnd::PendingPair StereoFrontEnd::TrackFrame(int index, const cv::Mat& image, const Pose& world_from_camera) {
  PendingPair pending;
  StereoPair& pair = pending.pair;
  pair.current = index;
  Entry entry = Prepare(index, image, world_from_camera, &pair.timings);
  auto start = std::chrono::steady_clock::now();
  const Entry* reference = nullptr;
  if (kind_ == FrontEndKind::kPhotoSet) {
    // Selection and motion in one (their timings its own): a candidate whose motion fails gives way to the next.
    if (SelectPhotoReference(entry, &pair, &reference)) {
      // The photo's attitude from now on is the images': its reference's, turned by the pair's
      // rotation (R_world_current = R_world_reference R_current_reference^T). Its position
      // stays the prior's.
      entry.world_from_camera.rotation = (reference->world_from_camera.rotation * pair.motion.rotation.conjugate()).normalized();
      UpdateScale(entry.world_from_camera, &pair);
      Defer(*reference, entry, &pending);
      UpdateRelief(pair);
    }
  } else if (SelectReference(entry, &pair, &reference)) {
    pair.timings.select_ms = MillisecondsSince(start);
    start = std::chrono::steady_clock::now();
    auto motion = motion_.Estimate(pair.reference_points, pair.current_points, K_, pair.baseline_m);
    pair.timings.motion_ms = MillisecondsSince(start);
    if (AcceptMotion(motion, reference->world_from_camera, world_from_camera, &pair)) {
      UpdateScale(world_from_camera, &pair);
      Defer(*reference, entry, &pending);
      // Also when the dense part is not wanted (Remember): the relief and the scale filter
      // learn from the tracks as in a whole run, and later frames select their references with
      // them.
      UpdateRelief(pair);
    }
  } else {
    pair.timings.select_ms = MillisecondsSince(start);
  }
  Keep(std::move(entry));
  return pending;
}

void StereoFrontEnd::Densify(PendingPair* pending) {
  if (pending->densify) {
    if (!pending->rectified) RectifyPending(pending);
    DensifyPair(&pending->pair);
  }
  // The earlier pairs fill holes only in an unbroken run of pairs: after a gap they may be far.
  if (!pending->pair.valid) fusion_.Clear();
  pending->reference_image.release();
  pending->current_image.release();
}

bool StereoFrontEnd::AcceptMotion(const StatusOr<RelativeMotion>& motion, const Pose& world_from_reference,
                                  const Pose& world_from_current, StereoPair* pair) const {
  if (!motion.ok()) {
    pair->reject_reason = motion.status().message();
    pair->reject_stage = "motion";
    return false;
  }
  // A nearly planar scene lets the five-point solution trade rotation for translation: a
  // motion with the translation swung towards the optical axis can fit the tracks as well as
  // the true one. The pose prior, however rough, tells them apart.
  const double prior_angle_deg = PriorTranslationAngleDeg(world_from_reference, world_from_current, motion->translation);
  if (options_.motion.max_prior_angle_deg > 0 && prior_angle_deg > options_.motion.max_prior_angle_deg) {
    pair->reject_reason = Format("translation %.0f deg from the pose prior's direction (at most %.0f deg)",
                                 prior_angle_deg, options_.motion.max_prior_angle_deg);
    pair->reject_stage = "motion";
    return false;
  }
  pair->motion = *motion;
  return true;
}

void StereoFrontEnd::DensifyPair(StereoPair* pair) {
  auto start = std::chrono::steady_clock::now();
  pair->min_disparity_px = GroundMinDisparity(*pair);
  if (kind_ == FrontEndKind::kPhotoSet) PhotoSearchRange(pair);
  else pair->num_disparities = SearchRange(*pair);
  BlockMatcherOptions wider = options_.matcher;
  wider.num_disparities = pair->num_disparities;
  const BlockMatcher matcher(wider);
  matcher.ComputeUnguarded(pair->left, pair->right, &pair->disparity, pair->min_disparity_px);
  pair->timings.match_ms = MillisecondsSince(start);
  if (options_.fused_pairs > 0) {
    start = std::chrono::steady_clock::now();
    RectifiedView view;
    view.K_rect = pair->K_rect;
    view.world_from_rect = pair->world_from_reference.rotation.toRotationMatrix() * pair->rect_from_reference.transpose();
    view.centre_world = pair->world_from_reference.translation;
    view.baseline_m = pair->baseline_m;
    view.min_disparity_px = pair->min_disparity_px;
    view.num_disparities = pair->num_disparities;
    cv::Mat own = pair->disparity.clone();
    pair->fused_px = fusion_.Fill(view, &pair->disparity);
    fusion_.Keep(view, std::move(own));
    pair->timings.fuse_ms = MillisecondsSince(start);
  }
  start = std::chrono::steady_clock::now();
  matcher.Guard(&pair->disparity);
  pair->timings.match_ms += MillisecondsSince(start);
  start = std::chrono::steady_clock::now();
  Triangulate(pair);
  pair->timings.triangulate_ms = MillisecondsSince(start);
  pair->valid = true;
}

bool StereoFrontEnd::SelectReference(const Entry& current, StereoPair* pair, const Entry** reference) const {
  const Eigen::Vector3d& c = current.world_from_camera.translation;
  SetPairTargets(current.world_from_camera, pair);
  double longest = 0;
  for (auto it = frames_.rbegin(); it != frames_.rend(); ++it) {
    const double baseline = (it->world_from_camera.translation - c).norm();
    longest = std::max(longest, baseline);
    if (baseline < pair->required_baseline_m) continue;
    pair->reference = it->index;
    pair->estimator_baseline_m = pair->baseline_m = baseline;
    pair->track_ids.clear();
    pair->reference_points.clear();
    pair->current_points.clear();
    for (const auto& [id, p] : current.tracks.points) {
      auto ref = it->tracks.points.find(id);
      if (ref == it->tracks.points.end()) continue;
      pair->track_ids.push_back(id);
      pair->reference_points.push_back(ref->second);
      pair->current_points.push_back(p);
    }
    pair->shared_tracks = static_cast<int>(pair->current_points.size());
    if (pair->shared_tracks < options_.min_shared_tracks) {
      pair->reject_reason = std::to_string(pair->shared_tracks) + " tracks shared with frame " +
                            std::to_string(it->index) + ", fewer than " + std::to_string(options_.min_shared_tracks);
      pair->reject_stage = "tracks";
      return false;
    }
    *reference = &*it;
    return true;
  }
  pair->reject_reason = Format("baseline %.3f m in the frame list, %.3f m needed", longest, pair->required_baseline_m);
  pair->reject_stage = "baseline";
  return false;
}

// Rectification (Fusiello, Trucco and Verri 2000): both views are turned to one orientation whose
// x axis is the baseline, so epipolar lines are image rows and the reference is the left view.
void StereoFrontEnd::Rectify(const cv::Mat& reference_image, const cv::Mat& current_image, StereoPair* pair) const {
  const Eigen::Matrix3d R = pair->motion.rotation.toRotationMatrix();  // current_from_reference
  const Eigen::Vector3d centre_current = -R.transpose() * pair->motion.translation;  // in the reference frame
  const Eigen::Vector3d x = centre_current.normalized();
  const Eigen::Vector3d axis = (Eigen::Vector3d::UnitZ() + R.transpose() * Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = axis.cross(x).normalized();
  const Eigen::Vector3d z = x.cross(y);
  Eigen::Matrix3d rect_from_reference;
  rect_from_reference.row(0) = x;
  rect_from_reference.row(1) = y;
  rect_from_reference.row(2) = z;
  const Eigen::Matrix3d rect_from_current = rect_from_reference * R.transpose();
  // One principal point for both views (so disparity stays f b / Z): where the reference's
  // image centre lands.
  Eigen::Matrix3d K_rect = K_;
  const Eigen::Vector3d centre_ray = rect_from_reference * K_.inverse() * Eigen::Vector3d(K_(0, 2), K_(1, 2), 1);
  K_rect(0, 2) = K_(0, 2) - K_(0, 0) * centre_ray.x() / centre_ray.z();
  K_rect(1, 2) = K_(1, 2) - K_(1, 1) * centre_ray.y() / centre_ray.z();
  cv::Size size(camera_.width, camera_.height);
  // A survey's baseline may run along the image's short side: rotated to the rows, the view
  // would not fit the camera's own frame.
  if (kind_ == FrontEndKind::kPhotoSet) FitRectifiedCanvas(K_, rect_from_reference, &K_rect, &size);
  const Eigen::Matrix3d H_ref = K_rect * rect_from_reference * K_.inverse();
  const Eigen::Matrix3d H_cur = K_rect * rect_from_current * K_.inverse();
  cv::Mat h_ref, h_cur;
  cv::eigen2cv(H_ref, h_ref);
  cv::eigen2cv(H_cur, h_cur);
  cv::warpPerspective(reference_image, pair->left, h_ref, size, cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0);
  cv::warpPerspective(current_image, pair->right, h_cur, size, cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0);
  pair->K_rect = K_rect;
  pair->rect_from_reference = rect_from_reference;
  // How well the rows line up: the median vertical offset of the inlier tracks after
  // rectification. SAD over a 5 x 5 window degrades visibly from a few tenths of a pixel.
  std::vector<double> offsets;
  for (std::size_t i = 0; i < pair->reference_points.size(); ++i) {
    if (i < pair->motion.inlier_mask.size() && !pair->motion.inlier_mask[i]) continue;
    const Eigen::Vector3d a = H_ref * Eigen::Vector3d(pair->reference_points[i].x, pair->reference_points[i].y, 1);
    const Eigen::Vector3d b = H_cur * Eigen::Vector3d(pair->current_points[i].x, pair->current_points[i].y, 1);
    offsets.push_back(std::fabs(a.y() / a.z() - b.y() / b.z()));
  }
  pair->row_offset_px_median = Median(std::move(offsets));
}

// No surface lies below the ground, so no disparity is below the ground plane's: its lowest
// value over the rectified image (at a corner, 1/Z being linear in the pixel for a plane),
// scaled by ground_disparity_fraction for margin, is where the search starts. Searching from 0
// would spend most of the matcher's time on depths the scene does not have.
int StereoFrontEnd::GroundMinDisparity(const StereoPair& pair) const {
  const double h = pair.world_from_reference.translation.z() - mission_.ground_level_m;
  if (options_.ground_disparity_fraction <= 0 || h <= 0) return 0;
  // World up in the rectified frame; a ray r meets the ground at depth Z = -h / (up . r).
  const Eigen::Vector3d up = pair.rect_from_reference *
                             (pair.world_from_reference.rotation.inverse() * Eigen::Vector3d::UnitZ());
  const Eigen::Matrix3d k_inv = pair.K_rect.inverse();
  double lowest = 1e300;
  for (double u : {0.0, camera_.width - 1.0}) {
    for (double v : {0.0, camera_.height - 1.0}) {
      const double down = -up.dot(k_inv * Eigen::Vector3d(u, v, 1));
      if (down <= 0) return 0;  // this corner sees the horizon: every depth is possible
      lowest = std::min(lowest, pair.K_rect(0, 0) * pair.baseline_m * down / h);
    }
  }
  return static_cast<int>(std::floor(options_.ground_disparity_fraction * lowest));
}

// With the automatic z_acc the depth accuracy is sized to the search range (DepthAccuracyAt).
// With a fixed one the range follows the scene instead: the nearest surface the pair's sparse
// tracks show (NearestTrackDepth, as for the relief) must lie within
// nearest_surface_range_fraction of it. The tracks are not limited by any range, and nothing of
// the truth is read: an operator's stereo range, sized by what the camera sees.
int StereoFrontEnd::SearchRange(const StereoPair& pair) const {
  const int configured = options_.matcher.num_disparities;
  if (mission_.depth_accuracy_m <= 0 || pair.track_depths_m.size() < 3) return configured;
  const double nearest_m = NearestTrackDepth(pair);
  if (!(nearest_m > 0)) return configured;
  const double nearest_px = pair.K_rect(0, 0) * pair.baseline_m / nearest_m;
  const int needed = 16 * static_cast<int>(std::ceil(nearest_px / options_.nearest_surface_range_fraction / 16));
  return std::clamp(needed, configured, kMaxSearchRange);
}

// The pair's inlier tracks (triangulated at unit baseline by the motion estimator), moved into
// the current camera, go to the scale filter; its baseline replaces the estimator's.
void StereoFrontEnd::UpdateScale(const Pose& world_from_current, StereoPair* pair) {
  if (kind_ == FrontEndKind::kPhotoSet) {
    // Photos share no track ids, and each pair stands alone: the prior's baseline as it is.
    const Eigen::Vector3d unit_t = pair->motion.translation.normalized();
    pair->baseline_m = pair->estimator_baseline_m;
    pair->motion.translation = unit_t * pair->baseline_m;
    pair->track_depths_m.clear();
    for (const Eigen::Vector3d& X : pair->motion.unit_points) {
      if (std::isfinite(X.z())) pair->track_depths_m.push_back(X.z() * pair->baseline_m);
    }
    return;
  }
  const Eigen::Matrix3d R = pair->motion.rotation.toRotationMatrix();
  const Eigen::Vector3d unit_t = pair->motion.translation.normalized();
  std::vector<long long> ids;
  std::vector<Eigen::Vector3d> points;
  std::vector<double> unit_depths;
  for (std::size_t i = 0; i < pair->track_ids.size(); ++i) {
    const Eigen::Vector3d& X = pair->motion.unit_points[i];
    if (!std::isfinite(X.z())) continue;  // not an inlier, or behind a camera
    ids.push_back(pair->track_ids[i]);
    points.push_back(R * X + unit_t);
    unit_depths.push_back(X.z());
  }
  // The ground from the current camera: the world's down in its frame (the estimator's
  // attitude) and its height above the mission's ground level.
  GroundView ground;
  ground.down_in_camera = world_from_current.rotation.inverse() * -Eigen::Vector3d::UnitZ();
  ground.altitude_m = pair->altitude_m;
  pair->scale = scale_.Update(ids, points, pair->estimator_baseline_m, &ground);
  pair->baseline_m = pair->scale.baseline_m;
  pair->track_depths_m.clear();
  for (double z : unit_depths) pair->track_depths_m.push_back(z * pair->baseline_m);
  pair->motion.translation = unit_t * pair->baseline_m;
}

// The relief: the nearest surface (NearestTrackDepth) as a share of the reference's altitude,
// capped at 0.8.
// The tracks, unlike the dense disparities, are not limited by the search range, so a roof
// that has come too close to be matched still raises the relief. The largest relief measured
// within the frame list's time window is kept: a roof that leaves the view for a moment is
// still in range when it returns.
void StereoFrontEnd::UpdateRelief(const StereoPair& pair) {
  if (pair.track_depths_m.size() < 20) return;
  const double altitude = pair.world_from_reference.translation.z() - mission_.ground_level_m;
  if (altitude <= 0) return;
  reliefs_.emplace_back(pair.current, std::clamp(1.0 - NearestTrackDepth(pair) / altitude, 0.0, 0.8));
  while (reliefs_.front().first <= pair.current - options_.frame_list_length) reliefs_.pop_front();
  relief_fraction_ = 0;
  for (const auto& [frame, relief] : reliefs_) relief_fraction_ = std::max(relief_fraction_, relief);
}

void StereoFrontEnd::Triangulate(StereoPair* pair) const {
  const double f = pair->K_rect(0, 0), cx = pair->K_rect(0, 2), cy = pair->K_rect(1, 2);
  const double b = pair->baseline_m;
  const Eigen::Matrix3d reference_from_rect = pair->rect_from_reference.transpose();
  const Eigen::Matrix3d world_rotation = pair->world_from_reference.rotation.toRotationMatrix();
  const Eigen::Vector3d world_origin = pair->world_from_reference.translation;
  const int stride = options_.point_stride_px;
  for (int v = 0; v < pair->disparity.rows; v += stride) {
    const float* row = pair->disparity.ptr<float>(v);
    for (int u = 0; u < pair->disparity.cols; u += stride) {
      const double d = row[u];
      if (d <= 0) continue;
      const double Z = f * b / d;
      const Eigen::Vector3d rect((u - cx) * Z / f, (v - cy) * Z / f, Z);
      const Eigen::Vector3d in_reference = reference_from_rect * rect;
      pair->points_reference.push_back(in_reference.cast<float>());
      pair->points_world.push_back((world_rotation * in_reference + world_origin).cast<float>());
      // dZ = Z^2 / (f b) dd
      pair->depth_sigma_m.push_back(static_cast<float>(Z * Z / (f * b) * options_.disparity_sigma_px));
    }
  }
}

}  // namespace perch
