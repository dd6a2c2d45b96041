#include "engine/stereo/motion_estimator.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

namespace perch {
namespace {

// Linear triangulation of one correspondence (pixels of the ideal pinhole, k_inv = K^-1) under
// cur_from_ref = (R, translation): the point in the reference frame, false when it falls
// behind either camera.
bool TriangulateCorrespondence(const Eigen::Matrix3d& k_inv, const Eigen::Matrix3d& R,
                               const Eigen::Vector3d& translation, const cv::Point2f& ref,
                               const cv::Point2f& cur, Eigen::Vector3d* X_ref) {
  // X = s a (reference frame); in the current frame R s a + t = u b, so [R a, -b] [s; u] = -t,
  // solved in the least-squares sense for the two depths along the rays.
  const Eigen::Vector3d a = k_inv * Eigen::Vector3d(ref.x, ref.y, 1);
  const Eigen::Vector3d b = k_inv * Eigen::Vector3d(cur.x, cur.y, 1);
  Eigen::Matrix<double, 3, 2> A;
  A.col(0) = R * a;
  A.col(1) = -b;
  const Eigen::Vector2d su = A.colPivHouseholderQr().solve(-translation);
  if (su[0] <= 0 || su[1] <= 0) return false;
  *X_ref = su[0] * a;
  return true;
}

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

// Sampson distance (pixels^2) of one correspondence under F = K^-T [t]x R K^-1.
double Sampson(const Eigen::Matrix3d& F, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d fa = F * a, ftb = F.transpose() * b;
  const double e = b.dot(fa);
  const double denominator = fa.x() * fa.x() + fa.y() * fa.y() + ftb.x() * ftb.x() + ftb.y() * ftb.y();
  return denominator > 0 ? e * e / denominator : 0;
}

// Gauss-Newton on the Sampson errors over 5 parameters: a rotation increment (3) and the
// translation direction's two tangent coordinates; Jacobians by central differences.
void Refine(const std::vector<cv::Point2f>& ref, const std::vector<cv::Point2f>& cur,
            const std::vector<unsigned char>& mask, const Eigen::Matrix3d& K, int iterations,
            Eigen::Matrix3d* R, Eigen::Vector3d* t) {
  const Eigen::Matrix3d k_inv = K.inverse();
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> pairs;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    if (!mask.empty() && !mask[i]) continue;
    pairs.emplace_back(Eigen::Vector3d(ref[i].x, ref[i].y, 1), Eigen::Vector3d(cur[i].x, cur[i].y, 1));
  }
  auto residuals = [&](const Eigen::Matrix3d& r, const Eigen::Vector3d& tt) {
    const Eigen::Matrix3d F = k_inv.transpose() * Skew(tt) * r * k_inv;
    Eigen::VectorXd res(pairs.size());
    for (std::size_t i = 0; i < pairs.size(); ++i) res[i] = std::sqrt(Sampson(F, pairs[i].first, pairs[i].second));
    return res;
  };
  auto apply = [&](const Eigen::Matrix<double, 5, 1>& p, Eigen::Matrix3d* r, Eigen::Vector3d* tt) {
    const Eigen::Vector3d w = p.head<3>();
    const double angle = w.norm();
    const Eigen::Matrix3d dr = angle > 1e-15 ? Eigen::AngleAxisd(angle, w / angle).toRotationMatrix()
                                              : Eigen::Matrix3d::Identity();
    *r = dr * *R;
    // Tangent basis of the unit sphere at t.
    Eigen::Vector3d u = t->cross(std::fabs(t->x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY()).normalized();
    const Eigen::Vector3d v = t->cross(u);
    *tt = (*t + p[3] * u + p[4] * v).normalized();
  };
  double cost = residuals(*R, *t).squaredNorm();
  for (int it = 0; it < iterations; ++it) {
    const Eigen::VectorXd r0 = residuals(*R, *t);
    Eigen::MatrixXd J(r0.size(), 5);
    for (int k = 0; k < 5; ++k) {
      Eigen::Matrix<double, 5, 1> step = Eigen::Matrix<double, 5, 1>::Zero();
      step[k] = 1e-6;
      Eigen::Matrix3d rp, rm;
      Eigen::Vector3d tp, tm;
      apply(step, &rp, &tp);
      apply(-step, &rm, &tm);
      J.col(k) = (residuals(rp, tp) - residuals(rm, tm)) / 2e-6;
    }
    const Eigen::Matrix<double, 5, 1> delta = (J.transpose() * J + 1e-9 * Eigen::MatrixXd::Identity(5, 5))
                                                  .ldlt()
                                                  .solve(-J.transpose() * r0);
    Eigen::Matrix3d r_new;
    Eigen::Vector3d t_new;
    apply(delta, &r_new, &t_new);
    const double new_cost = residuals(r_new, t_new).squaredNorm();
    if (new_cost >= cost) break;
    cost = new_cost;
    *R = r_new;
    *t = t_new;
    if (delta.norm() < 1e-10) break;
  }
}

// When a homography explains (nearly) as many correspondences as the essential matrix, the
// motion comes from its decomposition (Malis and Vargas 2007, as cv::decomposeHomographyMat):
// of the solutions that keep the points in front of both cameras, the one whose plane faces
// the camera most (largest |n_z|) — the other of an ambiguous pair has its normal along the
// translation. Returns false when the scene is not planar enough.
bool PlanarMotion(const std::vector<cv::Point2f>& ref, const std::vector<cv::Point2f>& cur, const cv::Mat& k,
                  double threshold_px, int essential_inliers, Eigen::Matrix3d* R, Eigen::Vector3d* t,
                  std::vector<unsigned char>* inlier_mask) {
  cv::Mat mask;
  const cv::Mat H = cv::findHomography(ref, cur, cv::RANSAC, 2.0 * threshold_px, mask, 2000, 0.999);
  if (H.empty()) return false;
  const int homography_inliers = cv::countNonZero(mask);
  if (homography_inliers < 0.9 * essential_inliers) return false;
  std::vector<cv::Mat> rotations, translations, normals;
  cv::decomposeHomographyMat(H, k, rotations, translations, normals);
  // Every solution is scored by triangulating the plane's points (cheirality included), so no
  // separate visibility filter is needed.
  std::vector<int> visible(rotations.size());
  for (std::size_t i = 0; i < visible.size(); ++i) visible[i] = static_cast<int>(i);
  // The solution that reprojects the plane's points best; within 10 % (an ambiguous pair), the
  // one whose plane faces the camera most.
  std::vector<unsigned char> homography_mask(mask.begin<unsigned char>(), mask.end<unsigned char>());
  Eigen::Matrix3d K;
  cv::cv2eigen(k, K);
  int best = -1;
  double best_error = 1e300, best_facing = -1;
  for (int i : visible) {
    Eigen::Matrix3d r;
    Eigen::Vector3d tt;
    cv::cv2eigen(rotations[i], r);
    cv::cv2eigen(translations[i], tt);
    if (tt.norm() < 1e-12) continue;
    const double error = MeanReprojectionError(ref, cur, K, Eigen::Quaterniond(r), tt.normalized(), homography_mask);
    const double facing = std::fabs(normals[i].at<double>(2));
    const bool clearly_better = error < 0.9 * best_error;
    const bool tie = error < 1.1 * best_error && facing > best_facing;
    if (best < 0 || clearly_better || tie) {
      best = i;
      best_error = std::min(best_error, error);
      best_facing = facing;
    }
  }
  if (best < 0) return false;
  cv::cv2eigen(rotations[best], *R);
  cv::cv2eigen(translations[best], *t);
  if (t->norm() < 1e-12) return false;  // a pure rotation: no baseline to triangulate with
  *t = t->normalized();
  inlier_mask->assign(mask.begin<unsigned char>(), mask.end<unsigned char>());
  return true;
}

}  // namespace

void MotionOptions::VisitFields(OptionsVisitor& v) {
  v.Field("ransac_threshold_px", ransac_threshold_px, {"px", "RANSAC inlier distance to the epipolar line", 0.05, 20});
  v.Field("ransac_confidence", ransac_confidence, {"", "RANSAC confidence", 0.5, 0.999999});
  v.Field("min_inliers", min_inliers, {"", "Fewest inlier correspondences for a valid pair (the paper: 40)", 8, 100000});
  v.Field("max_reprojection_error_px", max_reprojection_error_px, {"px", "Pairs with a larger mean reprojection error are discarded", 0.01, 20});
  v.Field("refinement_iterations", refinement_iterations, {"", "Gauss-Newton iterations on the Sampson error", 0, 100});
  v.Field("max_prior_angle_deg", max_prior_angle_deg,
          {"deg", "Pairs whose translation is further than this from the pose prior's direction are discarded; 0: any", 0, 180});
}

double MeanReprojectionError(const std::vector<cv::Point2f>& ref, const std::vector<cv::Point2f>& cur,
                             const Eigen::Matrix3d& K, const Eigen::Quaterniond& rotation,
                             const Eigen::Vector3d& translation, const std::vector<unsigned char>& mask,
                             std::vector<Eigen::Vector3d>* points) {
  const Eigen::Matrix3d k_inv = K.inverse();
  const Eigen::Matrix3d R = rotation.toRotationMatrix();
  if (points) points->assign(ref.size(), Eigen::Vector3d::Constant(std::nan("")));
  double sum = 0;
  int n = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    if (!mask.empty() && !mask[i]) continue;
    ++n;
    Eigen::Vector3d X;
    if (!TriangulateCorrespondence(k_inv, R, translation, ref[i], cur[i], &X)) {
      sum += 100;  // behind a camera: a gross error
      continue;
    }
    if (points) (*points)[i] = X;
    const Eigen::Vector3d pr = K * X;
    const Eigen::Vector3d pc = K * (R * X + translation);
    sum += 0.5 * (std::hypot(pr.x() / pr.z() - ref[i].x, pr.y() / pr.z() - ref[i].y) +
                  std::hypot(pc.x() / pc.z() - cur[i].x, pc.y() / pc.z() - cur[i].y));
  }
  return n ? sum / n : 0;
}

StatusOr<RelativeMotion> MotionEstimator::Estimate(const std::vector<cv::Point2f>& ref,
                                                   const std::vector<cv::Point2f>& cur,
                                                   const Eigen::Matrix3d& K, double baseline_m) const {
  if (ref.size() != cur.size()) return InvalidArgument("correspondence lists differ in length");
  if (static_cast<int>(ref.size()) < options_.min_inliers) {
    return FailedPrecondition(std::to_string(ref.size()) + " correspondences, fewer than " +
                              std::to_string(options_.min_inliers));
  }
  cv::Mat k;
  cv::eigen2cv(K, k);
  cv::Mat mask;
  cv::Mat E = cv::findEssentialMat(ref, cur, k, cv::RANSAC, options_.ransac_confidence,
                                   options_.ransac_threshold_px, mask);
  if (E.rows != 3 || E.cols != 3) return FailedPrecondition("no essential matrix");
  const int essential_inliers = cv::countNonZero(mask);
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  RelativeMotion motion;
  // A scene dominated by one plane (a flat roof, the ground, a calibration board) leaves the
  // essential matrix ambiguous: there the plane's homography is decomposed instead.
  if (PlanarMotion(ref, cur, k, options_.ransac_threshold_px, essential_inliers, &R, &t, &motion.inlier_mask)) {
    motion.planar = true;
  } else {
    cv::Mat r_cv, t_cv;
    cv::recoverPose(E, ref, cur, k, r_cv, t_cv, mask);
    cv::cv2eigen(r_cv, R);
    cv::cv2eigen(t_cv, t);
    motion.inlier_mask.assign(mask.begin<unsigned char>(), mask.end<unsigned char>());
    Refine(ref, cur, motion.inlier_mask, K, options_.refinement_iterations, &R, &t);
  }
  const int inliers = static_cast<int>(std::count(motion.inlier_mask.begin(), motion.inlier_mask.end(), 1));
  if (inliers < options_.min_inliers) {
    return FailedPrecondition(std::to_string(inliers) + " inliers, fewer than " + std::to_string(options_.min_inliers));
  }
  motion.rotation = Eigen::Quaterniond(R).normalized();
  motion.translation = t.normalized() * baseline_m;
  motion.inliers = inliers;
  motion.reprojection_error_px =
      MeanReprojectionError(ref, cur, K, motion.rotation, t.normalized(), motion.inlier_mask, &motion.unit_points);
  if (motion.reprojection_error_px > options_.max_reprojection_error_px) {
    return FailedPrecondition("mean reprojection error " + std::to_string(motion.reprojection_error_px) +
                              " px over " + std::to_string(options_.max_reprojection_error_px));
  }
  return motion;
}

}  // namespace perch
