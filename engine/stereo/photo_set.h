// The front end for sparse image sets: survey photos taken metres apart, where the image moves
// hundreds of pixels between shots and corner tracking from frame to frame finds nothing.
// Instead of tracks, each photo gets scale-invariant features at a working resolution; the
// pose prior proposes the photos whose ground footprint overlaps and whose baseline gives the
// depth accuracy wanted (b_min, Sect. II-A); descriptor matches with Lowe's ratio test, checked
// by the essential matrix in RANSAC (MotionEstimator), give the relative motion; the prior's
// baseline gives its scale, as the paper takes it from its EKF. Rectification, matching,
// landing maps and field are then the video front end's.
//
// Which front end runs is decided once per run (ChooseFrontEnd): the option forces one, or the
// session's frame spacing decides ("auto").
//
//   FrontEndChoice choice = ChooseFrontEnd(options.stereo, session, options.mission.ground_level_m);
//   StereoFrontEnd front(session.camera, options.stereo, options.mission, choice.kind);
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include "engine/core/geometry.h"
#include "engine/core/options.h"
#include "engine/session/camera.h"
#include "engine/stereo/survey_adjustment.h"

namespace perch {

struct Session;

struct PhotoSetOptions {
  // Photos are matched and densified at this width (pixels), the intrinsics scaled with them:
  // a 4000 px survey photo at full size would cost a minute a pair and gain nothing the
  // vehicle's footprint needs (at 40 m and 1000 px a pixel is about 7 cm on the ground).
  int working_width_px = 1000;
  int max_features = 4000;   // SIFT keypoints kept per photo (the strongest)
  double ratio_test = 0.8;   // Lowe's ratio: best match's distance over the second best's
  // A photo pairs with earlier photos whose prior footprint shares at least this much of its own.
  double min_overlap = 0.3;
  int max_candidates = 3;    // earlier photos tried, most overlapping first, until one verifies
  // The mean reprojection error the pair's inliers may have (px at the working width). Looser
  // than the video gate: SIFT keypoints are located to a few tenths of a pixel, not KLT's
  // hundredths, and an uncalibrated lens adds its distortion.
  double max_reprojection_error_px = 1.0;
  // "auto" picks this front end when consecutive frames lie more than this share of the image
  // width apart on the ground (by the pose prior, median), beyond what the tracker follows.
  double auto_image_motion_fraction = 0.1;
  // A replay has every photo before the dense pass: bundle-adjust them all first (the poses,
  // and for an uncalibrated camera the focal length and k1), then densify with what it found.
  bool adjust = true;
  SurveyAdjustmentOptions adjustment;

  void VisitFields(OptionsVisitor& v);
  bool Check(std::string* error) const;
};

enum class FrontEndKind { kVideo, kPhotoSet };
const char* FrontEndName(FrontEndKind kind);  // "video", "photo_set"

struct FrontEndChoice {
  FrontEndKind kind = FrontEndKind::kVideo;
  std::string reason;  // for the report: "forced by stereo.front_end", "frames move 21 % ..."
};

// `option`: StereoOptions::front_end ("auto", "video" or "photo_set").
FrontEndChoice ChooseFrontEnd(const std::string& option, const PhotoSetOptions& photo_set, const Session& session,
                              double ground_level_m);

// The camera seen through an image resized to width x height (pixel centres kept: a pixel's
// centre u maps to (u + 0.5) s - 0.5).
CameraModel ResizedCamera(const CameraModel& camera, int width, int height);

struct PhotoFeatures {
  std::vector<cv::Point2f> points;  // keypoint positions, pixels
  cv::Mat descriptors;              // one row a keypoint, CV_32F
  // An approximate nearest-neighbour index of the descriptors (FLANN's randomised k-d trees),
  // built once: a photo is matched with several others.
  cv::Ptr<cv::DescriptorMatcher> index;
};

PhotoFeatures DetectPhotoFeatures(const cv::Mat& grey, int max_features);

// Mutual nearest neighbours that pass the ratio test: corresponding positions in a and b, and
// the keypoints' indices in each.
void MatchPhotoFeatures(const PhotoFeatures& a, const PhotoFeatures& b, double ratio,
                        std::vector<cv::Point2f>* points_a, std::vector<cv::Point2f>* points_b,
                        std::vector<int>* indices_a, std::vector<int>* indices_b);

// The share of camera a's ground footprint (the plane z = ground_z) that camera b also sees,
// by the poses alone (K: the ideal pinhole of both, width x height pixels). 0 when a does not
// see the ground.
double FootprintOverlap(const Pose& world_from_a, const Pose& world_from_b, const Eigen::Matrix3d& K, int width,
                        int height, double ground_z);

// Sizes a rectified view to hold all of the image (size: the camera's on entry): K_rect's
// principal point moves so that the warped corners (by K_rect rect_from_camera K^-1) start at
// 0, and the size becomes their extent, at most twice the image's longer side each way.
void FitRectifiedCanvas(const Eigen::Matrix3d& K, const Eigen::Matrix3d& rect_from_camera, Eigen::Matrix3d* K_rect,
                        cv::Size* size);

}  // namespace perch
