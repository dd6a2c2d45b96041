// The dense motion stereo front end of Sect. II-A, one frame at a time: undistort, track,
// keep a fixed-length frame list, select the reference frame, estimate the relative motion,
// rectify, match (SAD 5x5) and triangulate into world points with their depth uncertainty.
//
// Pair selection: the depth accuracy wanted at ground level, z_acc = h^2 dd / (f b), gives the
// minimum baseline b_min = h^2 dd / (f z_acc) for the altitude h above the ground, the focal
// length f and the disparity resolution dd; the reference is the most recent frame at least
// b_min away (by the estimator's poses) that still shares min_shared_tracks tracks.
//
//   StereoFrontEnd front(session.camera, options.stereo, options.mission);
//   for (int i = 0; i < n; ++i) {
//     StereoPair pair = front.Process(i, image_i, session.frames[i].world_from_camera);
//     if (pair.valid) { ... pair.points_world ... }
//   }
#pragma once

#include <deque>
#include <map>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "engine/core/geometry.h"
#include "engine/core/options.h"
#include "engine/session/camera.h"
#include "engine/session/mission_options.h"
#include "engine/stereo/block_matcher.h"
#include "engine/stereo/disparity_fusion.h"
#include "engine/stereo/motion_estimator.h"
#include "engine/stereo/photo_set.h"
#include "engine/stereo/scale_filter.h"
#include "engine/stereo/survey_adjustment.h"
#include "engine/stereo/tracker.h"

namespace perch {

struct StereoOptions {
  // "video" tracks corners frame to frame; "photo_set" matches descriptors between photos the
  // pose prior pairs (PhotoSetOptions); "auto" decides by the session's frame spacing.
  std::string front_end = "auto";
  int frame_list_length = 120;            // frames kept: 4 s at 30 Hz
  // The depth accuracy wanted at ground level is the mission's (MissionOptions::depth_accuracy_m).
  // Automatic (0) — the finest the search range allows: the nearest surface (a roof) must stay
  // within a share p of the range (nearest_surface_range_fraction), so the ground gets
  // d = p n (1 - q) with q the relief (the nearest surface's height as a share of the altitude,
  // from the sparse tracks of every pair, the largest within the frame list's window;
  // initial_relief_fraction before the first), and z_acc = h dd / d. With a fixed z_acc the
  // search range grows instead, pair by pair, until the nearest tracked surface lies within that
  // share of it (matcher.num_disparities is then the least range searched).
  double initial_relief_fraction = 0.6;
  double nearest_surface_range_fraction = 0.8;
  double ground_disparity_fraction = 0.8;  // the search starts at 0.8x the ground's disparity
  double disparity_resolution_px = 1.0;   // dd in z_acc = h^2 dd / (f b)
  int min_shared_tracks = 40;             // the paper: more than 40 feature matches
  double disparity_sigma_px = 0.25;       // matching noise behind each point's depth sigma
  int point_stride_px = 4;                // triangulate every n-th pixel in x and y
  double cloud_voxel_m = 0.05;            // voxel size of the accumulated point cloud (cloud.ply), m
  // Earlier pairs whose disparities fill the current pair's holes (DisparityFusion); 0: none.
  int fused_pairs = 0;
  TrackerOptions tracker;
  MotionOptions motion;
  ScaleOptions scale;
  BlockMatcherOptions matcher;
  PhotoSetOptions photo_set;

  void VisitFields(OptionsVisitor& v);
  bool Check(std::string* error) const;
  // z_acc for a camera at `altitude_m` above the ground, the scene's relief `relief_fraction`:
  // `target_m` when it is set (> 0), else the automatic one.
  double DepthAccuracyAt(double target_m, double altitude_m, double relief_fraction) const;
  // b_min = h^2 dd / (f z_acc): the shortest baseline that gives z_acc at `altitude_m` with the
  // focal length `focal_px` (Sect. II-A).
  double MinimumBaselineM(double altitude_m, double focal_px, double depth_accuracy_m) const;
};

struct StereoTimings {
  double undistort_ms = 0, track_ms = 0, select_ms = 0, motion_ms = 0, rectify_ms = 0,
         match_ms = 0, fuse_ms = 0, triangulate_ms = 0;
  double total_ms() const {
    return undistort_ms + track_ms + select_ms + motion_ms + rectify_ms + match_ms + fuse_ms + triangulate_ms;
  }
};

// One processed frame. The reference is the left view of the rectified pair.
struct StereoPair {
  bool valid = false;
  std::string reject_reason;  // why there is no pair ("baseline 0.31 m in the frame list, ...")
  std::string reject_stage;   // "baseline", "tracks" or "motion"
  int current = -1, reference = -1;  // session frame indices
  double altitude_m = 0, required_baseline_m = 0, expected_depth_accuracy_m = 0;
  double estimator_baseline_m = 0;  // |c_current - c_reference| by the estimator's poses
  double baseline_m = 0;            // the metric scale the pair is triangulated with
  ScaleEstimate scale;
  int shared_tracks = 0;
  RelativeMotion motion;  // current_from_reference (metric)
  std::vector<long long> track_ids;  // the shared tracks: ids and undistorted pixels
  std::vector<cv::Point2f> reference_points, current_points;
  // Photo sets: the matches' keypoint indices in each photo (a photo's keypoints keep theirs in
  // every pair it is in, so pairs sharing a photo can be chained through them).
  std::vector<int> reference_features, current_features;
  std::vector<double> track_depths_m;  // the inlier tracks' depths in the reference camera
  cv::Mat left, right, disparity;  // rectified reference and current; disparity CV_32FC1
  int min_disparity_px = 0;        // where the search started (below the ground's disparity)
  int num_disparities = 0;         // and below which it ended (SearchRange)
  int fused_px = 0;                // holes filled from earlier pairs before the edge guard (fused_pairs)
  double row_offset_px_median = 0;  // inlier tracks' vertical offset after rectification; NaN: none
  Eigen::Matrix3d K_rect = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d rect_from_reference = Eigen::Matrix3d::Identity();
  Pose world_from_reference;  // the estimator's pose of the reference camera
  std::vector<Eigen::Vector3f> points_world;
  std::vector<float> depth_sigma_m;
  std::vector<Eigen::Vector3f> points_reference;  // the same points in the reference camera
  StereoTimings timings;
};

// A photo set's bundle adjustment (StereoFrontEnd::AdjustSurvey) as the report gives it; the
// lens in the session camera's pixels.
struct SurveyReport {
  int photos = 0, tracks = 0, observations_used = 0, observations_dropped = 0;
  double rms_px = 0;  // at the working width
  bool lens_estimated = false;  // false: a calibrated lens, kept as it is
  // The lens with both free, and what is used: a parameter the survey cannot determine keeps
  // its prior, and `*_why` says so.
  double free_focal_px = 0, free_focal_sigma_px = 0, free_k1 = 0, free_k1_sigma = 0;
  double exif_focal_px = 0, focal_px = 0, k1 = 0;
  std::string focal_why, k1_why;
  // How far the adjustment moved the prior's camera centres (m): the GPS's error as the images
  // see it.
  double moved_median_m = 0, moved_max_m = 0;
};

class StereoFrontEnd {
 public:
  // `mission`: the ground level (altitudes are measured from it) and the depth accuracy wanted.
  // `kind`: which front end (ChooseFrontEnd); a photo set works on the photos resized to
  // photo_set.working_width_px, so K() and the pairs' images are at that size.
  StereoFrontEnd(const CameraModel& camera, const StereoOptions& options, const MissionOptions& mission,
                 FrontEndKind kind = FrontEndKind::kVideo);
  // `image`: the raw 8-bit grey frame; `world_from_camera`: the estimator's pose.
  StereoPair Process(int index, const cv::Mat& image, const Pose& world_from_camera);

  // Process in two parts, for a pipeline that tracks frame k+1 while frame k is matched: Track
  // does everything but the matching (the frame list, the reference, the motion, the scale,
  // the relief, and with `dense` the rectified views) and Densify the rest (match, fuse,
  // triangulate). Track(k+1) may run on one thread while Densify(k) runs on another: they share
  // no state. Densify takes the frames in their order (the fusion of earlier pairs), one at a time.
  struct PendingPair {
    StereoPair pair;          // the frame's pair once Densify has run
    bool densify = false;     // the motion was accepted: Densify makes the pair valid
    bool rectified = false;   // pair.left and pair.right hold the rectified views
    cv::Mat reference_image, current_image;  // undistorted, until rectified; shared, never written again
  };
  PendingPair Track(int index, const cv::Mat& image, const Pose& world_from_camera, bool dense = true);
  void Densify(PendingPair* pending);
  // Process without the dense part: undistorts and tracks the frame, selects its reference and
  // estimates the relative motion (so the scale filter and the relief learn as in a whole run),
  // keeps it in the frame list, but rectifies, matches and triangulates nothing. For starting a
  // replay part way through a session: the frames before its first one prepare the state the
  // first one is processed in (about a tenth of Process's time).
  void Remember(int index, const cv::Mat& image, const Pose& world_from_camera);
  // The ideal pinhole of the undistorted frames.
  const Eigen::Matrix3d& K() const { return K_; }
  // The scene's relief as last measured (see StereoOptions::initial_relief_fraction).
  double relief_fraction() const { return relief_fraction_; }
  FrontEndKind kind() const { return kind_; }

  // Photo sets whose photos are all at hand before the dense pass (a replay): each photo is
  // prepared, matched with and verified against its candidates, and given its images' attitude
  // as Process would, but nothing is densified; AdjustSurvey then bundle-adjusts them all
  // (survey_adjustment.h), and Process densifies each surveyed photo's pair with the adjusted
  // poses and lens (its image argument is then not needed: the photo is kept).
  void SurveyPhoto(int index, const cv::Mat& image, const Pose& world_from_camera);
  // `estimate_lens`: the focal length and k1 too (an uncalibrated camera). When it fails the
  // survey is dropped and Process pairs the photos one by one as without it.
  Status AdjustSurvey(bool estimate_lens, const SurveyAdjustmentOptions& options);
  bool surveyed(int index) const { return adjusted_ && survey_reference_.count(index) > 0; }
  // What the adjustment found (null before it ran).
  struct SurveySummary {
    SurveyReport report;
    SurveyResult result;  // the solve whose poses are used; its lens at the working width
  };
  const std::optional<SurveySummary>& survey() const { return survey_; }
  // The grey level (0-255) a surveyed photo shows at world point `p`: the photo that sees it
  // nearest its image centre, sampled bilinearly in its undistorted image with the adjusted
  // pose. False when no photo sees it. What an orthophoto is made of.
  bool SurveyIntensity(const Eigen::Vector3d& p, float* grey) const;

 private:
  struct Entry {
    int index;
    Pose world_from_camera;
    cv::Mat undistorted;
    TrackedFrame tracks;      // video
    PhotoFeatures features;   // photo set
    cv::Mat working;          // photo set: as resized, before undistortion (the survey undistorts it again)
    Pose prior;               // photo set: the pose prior as given
  };
  // A verified photo pair of the survey: its inlier keypoints, index for index.
  struct SurveyPair {
    int reference = -1, current = -1;
    std::vector<int> reference_features, current_features;
  };
  // Sets pair->motion, or says why the motion is refused (failed, or against the pose prior).
  bool AcceptMotion(const StatusOr<RelativeMotion>& motion, const Pose& world_from_reference,
                    const Pose& world_from_current, StereoPair* pair) const;
  // Hands a pair whose motion is known to Densify: its views and the reference's pose.
  static void Defer(const Entry& reference, const Entry& current, PendingPair* pending);
  // Track's part for a frame that is not a surveyed photo.
  PendingPair TrackFrame(int index, const cv::Mat& image, const Pose& world_from_camera);
  // Warps the pending pair's views (pair.left, pair.right) and lets go of the unrectified ones.
  void RectifyPending(PendingPair* pending) const;
  // Matches and triangulates a rectified pair whose motion is known; it is then valid.
  void DensifyPair(StereoPair* pair);
  Entry Prepare(int index, const cv::Mat& image, const Pose& world_from_camera, StereoTimings* timings);
  void Keep(Entry entry);  // at the end of the frame list, dropping what falls off its start
  bool SelectReference(const Entry& current, StereoPair* pair, const Entry** reference) const;
  // The photo set's reference and motion in one (stereo_frontend_photo.cc): the pose prior's
  // candidates, most overlapping first, matched and verified until one passes.
  bool SelectPhotoReference(const Entry& current, StereoPair* pair, const Entry** reference) const;
  // The pose prior's candidates, most overlapping first (at most photo_set.max_candidates); when
  // there is none, pair says why.
  std::vector<const Entry*> PhotoCandidates(const Entry& current, StereoPair* pair) const;
  // Matches `current` with `earlier` and verifies the motion: pair holds them when true.
  bool VerifyPhotoPair(const Entry& earlier, const Entry& current, StereoPair* pair) const;
  // A surveyed photo's pair with the adjusted poses (stereo_frontend_survey.cc).
  PendingPair SurveyedPair(int index);
  // The tracks through the verified pairs' inliers, each photo a camera (`photos`, in the
  // frame list's order), initial points triangulated with the photos' attitudes.
  SurveyProblem MakeSurveyProblem(const std::vector<const Entry*>& photos,
                                  const std::unordered_map<int, int>& camera_of) const;
  // The altitude, z_acc and b_min of a pair whose current camera is at `world_from_current`.
  void SetPairTargets(const Pose& world_from_current, StereoPair* pair) const;
  // The undistortion maps of camera_ (empty without distortion).
  void MakeUndistortMaps();
  const Entry* FindEntry(int index) const;
  bool AcceptPhotoMotion(const StatusOr<RelativeMotion>& motion, const Entry& reference,
                         const Pose& world_from_current, StereoPair* pair) const;
  void PreparePhoto(const cv::Mat& image, Entry* entry, StereoTimings* timings) const;
  // Where a photo pair's search starts and ends: the ground's and the matches' disparities.
  void PhotoSearchRange(StereoPair* pair) const;
  // `pair->world_from_reference` set: the views warped, K_rect and rect_from_reference set.
  void Rectify(const cv::Mat& reference_image, const cv::Mat& current_image, StereoPair* pair) const;
  void Triangulate(StereoPair* pair) const;
  void UpdateRelief(const StereoPair& pair);
  void UpdateScale(const Pose& world_from_current, StereoPair* pair);
  int GroundMinDisparity(const StereoPair& pair) const;
  int SearchRange(const StereoPair& pair) const;
  static constexpr int kMaxSearchRange = 512;  // the matcher's own limit
  // A survey determines its focal length and k1 when its photos' altitudes span this share of
  // the altitude, or one looks this far from straight down (AdjustSurvey).
  static constexpr double kFocalAltitudeSpread = 0.1;
  static constexpr double kFocalObliqueDeg = 10.0;

  FrontEndKind kind_;
  CameraModel camera_;  // as the front end sees it (a photo set's resized)
  StereoOptions options_;
  MissionOptions mission_;
  Eigen::Matrix3d K_;
  cv::Mat map_x_, map_y_;  // undistortion, empty without distortion
  FeatureTracker tracker_;
  MotionEstimator motion_;
  MotionEstimator photo_motion_;  // the photo set's, with its own reprojection gate
  ScaleFilter scale_;
  DisparityFusion fusion_;
  std::deque<Entry> frames_;
  double relief_fraction_;
  std::deque<std::pair<int, double>> reliefs_;  // (frame, relief) within the frame list's window
  int full_width_;  // the session camera's width (a photo set's lens is reported at it)
  // The survey (photo sets): verified pairs, each photo's best reference, the adjustment.
  std::vector<SurveyPair> survey_pairs_;
  std::map<int, int> survey_reference_;
  bool adjusted_ = false;
  std::optional<SurveySummary> survey_;
};

}  // namespace perch
