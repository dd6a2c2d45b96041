// Bundle adjustment of a photo survey: every photo's pose, the points its keypoint tracks see,
// the focal length and one radial distortion coefficient, by Levenberg-Marquardt on the
// reprojection errors (Huber-weighted) and the pose prior's positions (the GPS's and the
// barometer's, each with its own sigma). The prior's positions fix where the survey lies and
// how large it is; the images fix everything else, so the pair baselines become consistent with
// one another and the lens is measured instead of read from EXIF.
//
// The lens is OpenCV's radial model with k1 alone: a point x, y on the normalised image plane is
// seen at u = f (1 + k1 r^2) x + cx, v = a f (1 + k1 r^2) y + cy, with a = fy / fx fixed (the
// image's resizing) and the principal point fixed at the prior's (it is poorly determined by a
// nadir survey and trades with the poses).
//
// The normal equations are reduced to the poses and the lens (Schur complement over the
// points), which stay few: a survey of n photos solves a 6n + 2 dense system per iteration.
//
//   SurveyProblem problem;  ... poses, points, observations
//   StatusOr<SurveyResult> r = AdjustSurvey(problem, SurveyAdjustmentOptions{});
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "engine/core/geometry.h"
#include "engine/core/options.h"
#include "engine/core/status.h"

namespace perch {

struct SurveyAdjustmentOptions {
  double sigma_horizontal_m = 2.0;  // the GPS positions' sigma (consumer GPS between shots)
  double sigma_vertical_m = 0.5;    // the barometric heights'
  double pixel_sigma_px = 0.5;      // a keypoint's location
  double huber_px = 1.0;            // residuals beyond this weigh linearly
  double outlier_px = 3.0;          // observations beyond this after a first solve are dropped
  // The lens' priors: the focal length as EXIF gives it within this share (a 35 mm equivalent
  // is rounded to a millimetre, the sensor's crop guessed), k1 about 0 within this. A nadir
  // survey at one altitude cannot tell the focal length from the ground's distance (f and
  // every depth scaled alike image the same): there the posterior stays the prior.
  double focal_prior_fraction = 0.05;
  double k1_prior_sigma = 0.2;
  int max_iterations = 30;

  void VisitFields(OptionsVisitor& v);
  bool Check(std::string* error) const { return CheckFieldSpecs(*this, error); }
};

struct SurveyObservation {
  int camera = 0, point = 0;
  Eigen::Vector2d pixel;  // as seen, through the lens
};

struct SurveyProblem {
  std::vector<Pose> prior;    // world_from_camera by the pose prior: its positions are measurements
  std::vector<Pose> initial;  // where the adjustment starts (the attitudes may differ from the prior's)
  double focal_px = 0;        // fx at the start
  double aspect = 1;          // fy / fx, kept
  double cx = 0, cy = 0;      // kept
  double k1 = 0;              // at the start
  std::vector<Eigen::Vector3d> points;  // world, at the start
  std::vector<SurveyObservation> observations;
};

struct SurveyResult {
  std::vector<Pose> poses;
  std::vector<Eigen::Vector3d> points;
  double focal_px = 0, k1 = 0;
  // One sigma of each from the adjustment's covariance (the reduced normal matrix's inverse):
  // how well the matches and the priors determine them. Near the prior's sigma, the matches
  // did not.
  double focal_sigma_px = 0, k1_sigma = 0;
  double rms_px = 0;  // of the observations kept
  int observations_used = 0, observations_dropped = 0;
  int iterations = 0;
};

StatusOr<SurveyResult> AdjustSurvey(const SurveyProblem& problem, const SurveyAdjustmentOptions& options);

// The pixel a camera-frame point is seen at through the radial lens (false behind the camera).
bool ProjectRadial(const Eigen::Vector3d& in_camera, double focal_px, double aspect, double cx, double cy, double k1,
                   Eigen::Vector2d* pixel);

}  // namespace perch
