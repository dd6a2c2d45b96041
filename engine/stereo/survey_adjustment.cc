#include "engine/stereo/survey_adjustment.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/LU>

namespace perch {
namespace {

using Matrix23 = Eigen::Matrix<double, 2, 3>;
using Matrix26 = Eigen::Matrix<double, 2, 6>;
using Matrix83 = Eigen::Matrix<double, 8, 3>;

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// The state being adjusted.
struct State {
  std::vector<Pose> poses;
  std::vector<Eigen::Vector3d> points;
  double f = 0, k1 = 0;
};

// One observation's residual and its Jacobians (camera: rotation perturbation then centre;
// lens: f, k1; point). False behind the camera.
struct Linearised {
  Eigen::Vector2d r;
  Matrix26 camera;
  Eigen::Matrix2d lens;
  Matrix23 point;
};

bool Linearise(const SurveyProblem& problem, const State& s, const SurveyObservation& o, Linearised* out) {
  const Pose& pose = s.poses[o.camera];
  const Eigen::Matrix3d Rt = pose.rotation.conjugate().toRotationMatrix();
  const Eigen::Vector3d p = Rt * (s.points[o.point] - pose.translation);
  if (p.z() <= 1e-6) return false;
  const double x = p.x() / p.z(), y = p.y() / p.z(), r2 = x * x + y * y, scale = 1 + s.k1 * r2;
  const double a = problem.aspect, f = s.f;
  out->r = Eigen::Vector2d(f * scale * x + problem.cx, a * f * scale * y + problem.cy) - o.pixel;
  Eigen::Matrix2d uv_xy;
  uv_xy << f * (scale + 2 * s.k1 * x * x), 2 * f * s.k1 * x * y, 2 * a * f * s.k1 * x * y,
      a * f * (scale + 2 * s.k1 * y * y);
  Matrix23 xy_p;
  xy_p << 1 / p.z(), 0, -x / p.z(), 0, 1 / p.z(), -y / p.z();
  const Matrix23 uv_p = uv_xy * xy_p;
  out->camera.leftCols<3>() = uv_p * Skew(p);  // p' = p + p x dtheta
  out->camera.rightCols<3>() = -uv_p * Rt;
  out->point = uv_p * Rt;
  out->lens << scale * x, f * r2 * x, a * scale * y, a * f * r2 * y;
  return true;
}

class Adjuster {
 public:
  Adjuster(const SurveyProblem& problem, const SurveyAdjustmentOptions& options)
      : problem_(problem), options_(options), cameras_(static_cast<int>(problem.prior.size())),
        lens_row_(6 * cameras_), size_(6 * cameras_ + 2), used_(problem.observations.size(), true) {
    Count();
  }

  // Levenberg-Marquardt from `s`, over the observations still used.
  int Solve(State* s) {
    double cost = Cost(*s);
    double lambda = 1e-3;
    int iteration = 0;
    for (; iteration < options_.max_iterations; ++iteration) {
      Eigen::VectorXd step_cameras;
      std::vector<Eigen::Vector3d> step_points;
      if (!Step(*s, lambda, &step_cameras, &step_points)) break;
      State trial = Apply(*s, step_cameras, step_points);
      const double trial_cost = Cost(trial);
      if (trial_cost < cost) {
        const bool converged = cost - trial_cost < 1e-9 * cost;
        *s = std::move(trial);
        cost = trial_cost;
        lambda = std::max(lambda / 3, 1e-9);
        if (converged) break;
      } else {
        lambda *= 4;
        if (lambda > 1e8) break;
      }
    }
    return iteration;
  }

  // Drops the observations whose residual exceeds the outlier threshold; how many.
  int DropOutliers(const State& s) {
    int dropped = 0;
    for (std::size_t i = 0; i < problem_.observations.size(); ++i) {
      Linearised l;
      if (!used_[i]) continue;
      if (!Linearise(problem_, s, problem_.observations[i], &l) || l.r.norm() > options_.outlier_px) {
        used_[i] = false;
        ++dropped;
      }
    }
    Count();
    return dropped;
  }

  // The result's spread: rms of the used observations, the lens' sigmas from the covariance.
  void Summarise(const State& s, SurveyResult* out) {
    double sum = 0;
    int n = 0;
    for (std::size_t i = 0; i < problem_.observations.size(); ++i) {
      Linearised l;
      if (!active_[i] || !Linearise(problem_, s, problem_.observations[i], &l)) continue;
      sum += l.r.squaredNorm();
      ++n;
    }
    out->observations_used = n;
    out->rms_px = n ? std::sqrt(sum / n) : 0;
    Eigen::MatrixXd S;
    Eigen::VectorXd g;
    std::vector<Eigen::Matrix3d> v_inverse;
    std::vector<Eigen::Vector3d> g_points;
    Reduce(s, 0, &S, &g, &v_inverse, &g_points);
    const Eigen::MatrixXd covariance = S.ldlt().solve(Eigen::MatrixXd::Identity(size_, size_));
    // The weights assume pixel_sigma; when the residuals say it is larger, so is the spread
    // (chi-square over the degrees of freedom: the observations and priors less the unknowns).
    std::vector<bool> seen(s.points.size(), false);
    for (std::size_t i = 0; i < problem_.observations.size(); ++i) {
      if (active_[i]) seen[problem_.observations[i].point] = true;
    }
    const int points = static_cast<int>(std::count(seen.begin(), seen.end(), true));
    const int dof = std::max(1, 2 * n + 3 * cameras_ + 2 - size_ - 3 * points);
    const double variance = std::max(1.0, Cost(s) / dof);
    out->focal_sigma_px = std::sqrt(std::max(0.0, covariance(lens_row_, lens_row_) * variance));
    out->k1_sigma = std::sqrt(std::max(0.0, covariance(lens_row_ + 1, lens_row_ + 1) * variance));
  }

 private:
  // A point seen by fewer than two photos says nothing of the poses or the lens: its
  // observations are left out.
  void Count() {
    std::vector<int> seen(problem_.points.size(), 0);
    for (std::size_t i = 0; i < problem_.observations.size(); ++i) seen[problem_.observations[i].point] += used_[i];
    active_.assign(problem_.observations.size(), false);
    for (std::size_t i = 0; i < problem_.observations.size(); ++i) {
      active_[i] = used_[i] && seen[problem_.observations[i].point] >= 2;
    }
  }

  double Weight(const Eigen::Vector2d& r) const {
    const double norm = r.norm();
    const double huber = norm <= options_.huber_px ? 1.0 : options_.huber_px / norm;
    return huber / (options_.pixel_sigma_px * options_.pixel_sigma_px);
  }

  double Cost(const State& s) const {
    double cost = 0;
    for (std::size_t i = 0; i < problem_.observations.size(); ++i) {
      if (!active_[i]) continue;
      Linearised l;
      if (!Linearise(problem_, s, problem_.observations[i], &l)) {
        cost += 1e6;  // a point behind a camera: refuse the step that put it there
        continue;
      }
      const double norm = l.r.norm(), h = options_.huber_px;
      const double rho = norm <= h ? norm * norm : 2 * h * norm - h * h;
      cost += rho / (options_.pixel_sigma_px * options_.pixel_sigma_px);
    }
    for (int c = 0; c < cameras_; ++c) cost += PriorResidual(s, c).squaredNorm();
    return cost + LensPriorResidual(s).squaredNorm();
  }

  Eigen::Vector3d PriorResidual(const State& s, int c) const {
    const Eigen::Vector3d d = s.poses[c].translation - problem_.prior[c].translation;
    return Eigen::Vector3d(d.x() / options_.sigma_horizontal_m, d.y() / options_.sigma_horizontal_m,
                           d.z() / options_.sigma_vertical_m);
  }

  Eigen::Vector2d LensPriorSigma() const {
    return Eigen::Vector2d(options_.focal_prior_fraction * problem_.focal_px, options_.k1_prior_sigma);
  }
  Eigen::Vector2d LensPriorResidual(const State& s) const {
    return Eigen::Vector2d(s.f - problem_.focal_px, s.k1 - problem_.k1).cwiseQuotient(LensPriorSigma());
  }

  int Row(int camera, int r) const { return r < 6 ? 6 * camera + r : lens_row_ + (r - 6); }

  // The normal equations reduced to the cameras and the lens (Schur complement over the
  // points); `lambda` damps the diagonal (Marquardt).
  void Reduce(const State& s, double lambda, Eigen::MatrixXd* S, Eigen::VectorXd* g,
              std::vector<Eigen::Matrix3d>* v_inverse, std::vector<Eigen::Vector3d>* g_points) {
    const std::size_t points = s.points.size();
    S->setZero(size_, size_);
    g->setZero(size_);
    std::vector<Eigen::Matrix3d> V(points, Eigen::Matrix3d::Zero());
    g_points->assign(points, Eigen::Vector3d::Zero());
    blocks_.assign(problem_.observations.size(), Matrix83::Zero());
    valid_.assign(problem_.observations.size(), false);
    for (std::size_t i = 0; i < problem_.observations.size(); ++i) {
      const SurveyObservation& o = problem_.observations[i];
      Linearised l;
      if (!active_[i] || !Linearise(problem_, s, o, &l)) continue;
      valid_[i] = true;
      const double w = Weight(l.r);
      Eigen::Matrix<double, 2, 8> J;
      J << l.camera, l.lens;
      const Eigen::Matrix<double, 8, 8> JtJ = w * J.transpose() * J;
      const Eigen::Matrix<double, 8, 1> Jtr = -w * J.transpose() * l.r;
      for (int a = 0; a < 8; ++a) {
        (*g)(Row(o.camera, a)) += Jtr(a);
        for (int b = 0; b < 8; ++b) (*S)(Row(o.camera, a), Row(o.camera, b)) += JtJ(a, b);
      }
      V[o.point] += w * l.point.transpose() * l.point;
      (*g_points)[o.point] -= w * l.point.transpose() * l.r;
      blocks_[i] = w * J.transpose() * l.point;
    }
    for (int c = 0; c < cameras_; ++c) {
      const Eigen::Vector3d r = PriorResidual(s, c);
      const Eigen::Vector3d inv_sigma(1 / options_.sigma_horizontal_m, 1 / options_.sigma_horizontal_m,
                                      1 / options_.sigma_vertical_m);
      for (int k = 0; k < 3; ++k) {
        (*S)(6 * c + 3 + k, 6 * c + 3 + k) += inv_sigma(k) * inv_sigma(k);
        (*g)(6 * c + 3 + k) -= inv_sigma(k) * r(k);
      }
    }
    const Eigen::Vector2d lens_sigma = LensPriorSigma(), lens_r = LensPriorResidual(s);
    for (int k = 0; k < 2; ++k) {
      (*S)(lens_row_ + k, lens_row_ + k) += 1 / (lens_sigma(k) * lens_sigma(k));
      (*g)(lens_row_ + k) -= lens_r(k) / lens_sigma(k);
    }
    for (int d = 0; d < size_; ++d) (*S)(d, d) += lambda * (*S)(d, d) + 1e-12;
    v_inverse->assign(points, Eigen::Matrix3d::Zero());
    for (std::size_t p = 0; p < points; ++p) {
      if (V[p].isZero()) continue;
      for (int d = 0; d < 3; ++d) V[p](d, d) += lambda * V[p](d, d) + 1e-9;
      (*v_inverse)[p] = V[p].inverse();
    }
    // S -= W V^-1 W^T over each point's observations, g -= W V^-1 g_p.
    by_point_.assign(points, {});
    for (std::size_t i = 0; i < problem_.observations.size(); ++i) {
      if (valid_[i]) by_point_[problem_.observations[i].point].push_back(static_cast<int>(i));
    }
    for (std::size_t p = 0; p < points; ++p) {
      const Eigen::Matrix3d& vi = (*v_inverse)[p];
      for (int a : by_point_[p]) {
        const Matrix83 wa = blocks_[a] * vi;
        const int ca = problem_.observations[a].camera;
        const Eigen::Matrix<double, 8, 1> ga = wa * (*g_points)[p];
        for (int r = 0; r < 8; ++r) (*g)(Row(ca, r)) -= ga(r);
        for (int b : by_point_[p]) {
          const Eigen::Matrix<double, 8, 8> block = wa * blocks_[b].transpose();
          const int cb = problem_.observations[b].camera;
          for (int r = 0; r < 8; ++r) {
            for (int q = 0; q < 8; ++q) (*S)(Row(ca, r), Row(cb, q)) -= block(r, q);
          }
        }
      }
    }
  }

  bool Step(const State& s, double lambda, Eigen::VectorXd* step_cameras, std::vector<Eigen::Vector3d>* step_points) {
    Eigen::MatrixXd S;
    Eigen::VectorXd g;
    std::vector<Eigen::Matrix3d> v_inverse;
    std::vector<Eigen::Vector3d> g_points;
    Reduce(s, lambda, &S, &g, &v_inverse, &g_points);
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(S);
    if (ldlt.info() != Eigen::Success) return false;
    *step_cameras = ldlt.solve(g);
    if (!step_cameras->allFinite()) return false;
    step_points->assign(s.points.size(), Eigen::Vector3d::Zero());
    for (std::size_t p = 0; p < s.points.size(); ++p) {
      Eigen::Vector3d rhs = g_points[p];
      for (int a : by_point_[p]) {
        const int ca = problem_.observations[a].camera;
        Eigen::Matrix<double, 8, 1> dc;
        for (int r = 0; r < 8; ++r) dc(r) = (*step_cameras)(Row(ca, r));
        rhs -= blocks_[a].transpose() * dc;
      }
      (*step_points)[p] = v_inverse[p] * rhs;
    }
    return true;
  }

  State Apply(const State& s, const Eigen::VectorXd& dc, const std::vector<Eigen::Vector3d>& dp) const {
    State t = s;
    for (int c = 0; c < cameras_; ++c) {
      const Eigen::Vector3d rotation = dc.segment<3>(6 * c);
      const double angle = rotation.norm();
      if (angle > 0) {
        t.poses[c].rotation = (t.poses[c].rotation * Eigen::Quaterniond(Eigen::AngleAxisd(angle, rotation / angle))).normalized();
      }
      t.poses[c].translation += dc.segment<3>(6 * c + 3);
    }
    t.f += dc(lens_row_);
    t.k1 += dc(lens_row_ + 1);
    for (std::size_t p = 0; p < t.points.size(); ++p) t.points[p] += dp[p];
    return t;
  }

  const SurveyProblem& problem_;
  SurveyAdjustmentOptions options_;
  int cameras_, lens_row_, size_;
  std::vector<bool> used_, active_, valid_;
  std::vector<Matrix83> blocks_;  // per observation: W = J_(camera, lens)^T w J_point
  std::vector<std::vector<int>> by_point_;
};

}  // namespace

void SurveyAdjustmentOptions::VisitFields(OptionsVisitor& v) {
  v.Field("sigma_horizontal_m", sigma_horizontal_m, {"m", "Sigma of the pose prior's horizontal positions (GPS)", 0.01, 100});
  v.Field("sigma_vertical_m", sigma_vertical_m, {"m", "Sigma of the pose prior's heights (barometer)", 0.01, 100});
  v.Field("pixel_sigma_px", pixel_sigma_px, {"px", "Sigma of a keypoint's location, at the working width", 0.01, 10});
  v.Field("huber_px", huber_px, {"px", "Reprojection errors beyond this weigh linearly (Huber)", 0.01, 100});
  v.Field("outlier_px", outlier_px, {"px", "Observations beyond this after the first solve are dropped", 0.1, 100});
  v.Field("focal_prior_fraction", focal_prior_fraction,
          {"", "Sigma of the focal length's prior (EXIF's) as a share of it", 1e-9, 1});
  v.Field("k1_prior_sigma", k1_prior_sigma, {"", "Sigma of k1's prior (about 0)", 1e-12, 10});
  v.Field("max_iterations", max_iterations, {"", "Levenberg-Marquardt iterations per solve", 1, 1000});
}

bool ProjectRadial(const Eigen::Vector3d& in_camera, double focal_px, double aspect, double cx, double cy, double k1,
                   Eigen::Vector2d* pixel) {
  if (in_camera.z() <= 1e-6) return false;
  const double x = in_camera.x() / in_camera.z(), y = in_camera.y() / in_camera.z();
  const double scale = 1 + k1 * (x * x + y * y);
  *pixel = Eigen::Vector2d(focal_px * scale * x + cx, aspect * focal_px * scale * y + cy);
  return true;
}

StatusOr<SurveyResult> AdjustSurvey(const SurveyProblem& problem, const SurveyAdjustmentOptions& options) {
  if (problem.prior.size() != problem.initial.size() || problem.prior.size() < 2) {
    return InvalidArgument("survey adjustment: needs two photos or more, with a prior and a start for each");
  }
  for (const SurveyObservation& o : problem.observations) {
    if (o.camera < 0 || o.camera >= static_cast<int>(problem.prior.size()) || o.point < 0 ||
        o.point >= static_cast<int>(problem.points.size())) {
      return InvalidArgument("survey adjustment: an observation names a photo or a point that does not exist");
    }
  }
  State s{problem.initial, problem.points, problem.focal_px, problem.k1};
  Adjuster adjuster(problem, options);
  SurveyResult out;
  out.iterations = adjuster.Solve(&s);
  out.observations_dropped = adjuster.DropOutliers(s);
  if (out.observations_dropped > 0) out.iterations += adjuster.Solve(&s);
  adjuster.Summarise(s, &out);
  if (!(s.f > 0) || !std::isfinite(s.k1)) return FailedPrecondition("survey adjustment: the focal length diverged");
  out.poses = s.poses;
  out.points = s.points;
  out.focal_px = s.f;
  out.k1 = s.k1;
  return out;
}

}  // namespace perch
