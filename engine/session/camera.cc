#include "engine/session/camera.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>
#include <Eigen/LU>

namespace perch {
namespace {

constexpr int kMaxNewtonIterations = 50;
constexpr double kConvergence = 1e-12;
constexpr double kTiny = 1e-15;

// CAHVORE's entrance-pupil polynomial e0 + e1 theta^2 + e2 theta^4.
double PupilPolynomial(const Eigen::Vector3d& e, double theta) {
  const double t2 = theta * theta;
  return e[0] + e[1] * t2 + e[2] * t2 * t2;
}

// chi(theta) for the linearity L: tan(L theta)/L (L > 0), sin(L theta)/L (L < 0), theta (L = 0).
double ChiFromTheta(double linearity, double theta) {
  if (linearity > kTiny) return std::tan(linearity * theta) / linearity;
  if (linearity < -kTiny) return std::sin(linearity * theta) / linearity;
  return theta;
}

double ThetaFromChi(double linearity, double chi) {
  if (linearity > kTiny) return std::atan(linearity * chi) / linearity;
  if (linearity < -kTiny) return std::asin(std::clamp(linearity * chi, -1.0, 1.0)) / linearity;
  return chi;
}

// The angle (from the axis) up to which chi(theta) stays finite and increasing.
double MaxTheta(double linearity) {
  if (std::fabs(linearity) > kTiny) return 0.5 * M_PI / std::fabs(linearity);
  return M_PI;
}

// Radial-tangential distortion of normalised coordinates (OpenCV's model).
Eigen::Vector2d DistortRadTan(const std::array<double, 5>& k, const Eigen::Vector2d& x) {
  const double r2 = x.squaredNorm();
  const double radial = 1 + r2 * (k[0] + r2 * (k[1] + r2 * k[4]));
  const double xy = x.x() * x.y();
  return {x.x() * radial + 2 * k[2] * xy + k[3] * (r2 + 2 * x.x() * x.x()),
          x.y() * radial + k[2] * (r2 + 2 * x.y() * x.y()) + 2 * k[3] * xy};
}

// d(r * radial(r))/dr > 0: beyond the first radius where it fails the polynomial folds back and
// a point would project to a wrong place.
bool RadialMonotonic(const std::array<double, 5>& k, double r2) {
  return 1 + r2 * (3 * k[0] + r2 * (5 * k[1] + r2 * 7 * k[4])) > 0;
}

double EquidistantTheta(const std::array<double, 5>& k, double theta) {
  const double t2 = theta * theta;
  return theta * (1 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3]))));
}

double EquidistantSlope(const std::array<double, 5>& k, double theta) {
  const double t2 = theta * theta;
  return 1 + t2 * (3 * k[0] + t2 * (5 * k[1] + t2 * (7 * k[2] + t2 * 9 * k[3])));
}

}  // namespace

const char* LensModelName(LensModel lens) {
  switch (lens) {
    case LensModel::kPinhole: return "pinhole";
    case LensModel::kEquidistant: return "equidistant";
    case LensModel::kCahvore: return "cahvore";
  }
  return "unknown";
}

bool ParseLensModel(const std::string& name, LensModel* lens) {
  for (LensModel l : {LensModel::kPinhole, LensModel::kEquidistant, LensModel::kCahvore}) {
    if (name == LensModelName(l)) {
      *lens = l;
      return true;
    }
  }
  return false;
}

// ---- CAHVORE -------------------------------------------------------------------------------

Cahvore Cahvore::FromPinhole(double fx, double fy, double cx, double cy) {
  Cahvore m;
  m.h = fx * Eigen::Vector3d::UnitX() + cx * m.a;
  m.v = fy * Eigen::Vector3d::UnitY() + cy * m.a;
  return m;
}

bool Cahvore::Project(const Eigen::Vector3d& point, Eigen::Vector2d* pixel) const {
  const Eigen::Vector3d p = point - c;
  const double zeta = p.dot(o);
  const Eigen::Vector3d lambda_vec = p - zeta * o;
  const double lambda = lambda_vec.norm();
  Eigen::Vector3d pp;  // the point as the linear CAHV part sees it, relative to C
  if (lambda < kTiny * (1 + p.norm())) {
    if (zeta <= 0) return false;
    pp = o;
  } else {
    // The ray from the entrance pupil C + delta(theta) O at angle theta to O passes through the
    // point: zeta sin(t) - lambda cos(t) - (t - sin(t)) E(t) = 0, with delta = (t/sin t - 1) E(t).
    double theta = std::atan2(lambda, zeta);
    for (int i = 0; i < kMaxNewtonIterations; ++i) {
      const double s = std::sin(theta), co = std::cos(theta);
      const double t2 = theta * theta;
      const double f = zeta * s - lambda * co - (theta - s) * PupilPolynomial(e, theta);
      const double df = zeta * co + lambda * s - (1 - co) * PupilPolynomial(e, theta) -
                        (theta - s) * (2 * e[1] * theta + 4 * e[2] * t2 * theta);
      if (std::fabs(df) < kTiny) return false;
      const double step = f / df;
      theta -= step;
      if (std::fabs(step) < kConvergence) break;
    }
    if (!(theta > 0) || theta >= MaxTheta(linearity)) return false;
    const double chi = ChiFromTheta(linearity, theta);
    const double chi2 = chi * chi;
    const double mu = r[0] + chi2 * (r[1] + chi2 * r[2]);
    pp = o + (1 + mu) * chi * (lambda_vec / lambda);
  }
  const double alpha = pp.dot(a);
  if (alpha <= kTiny) return false;
  *pixel = {pp.dot(h) / alpha, pp.dot(v) / alpha};
  return true;
}

bool Cahvore::Unproject(const Eigen::Vector2d& pixel, Eigen::Vector3d* origin,
                        Eigen::Vector3d* direction) const {
  // The CAHV ray: d . (H - x A) = 0 and d . (V - y A) = 0, pointing forward along A.
  Eigen::Vector3d d = (v - pixel.y() * a).cross(h - pixel.x() * a);
  if (d.dot(a) < 0) d = -d;
  if (d.norm() < kTiny) return false;
  d.normalize();
  const double zeta = d.dot(o);
  const Eigen::Vector3d lambda_vec = d - zeta * o;
  const double lambda = lambda_vec.norm();
  if (lambda < kTiny) {
    *origin = c;
    *direction = o;
    return true;
  }
  if (zeta <= kTiny) return false;
  // Undo the radial distortion: chi (1 + mu(chi)) = lambda / zeta.
  const double target = lambda / zeta;
  double chi = target;
  for (int i = 0; i < kMaxNewtonIterations; ++i) {
    const double chi2 = chi * chi;
    const double g = chi * (1 + r[0] + chi2 * (r[1] + chi2 * r[2])) - target;
    const double dg = 1 + r[0] + chi2 * (3 * r[1] + 5 * chi2 * r[2]);
    if (std::fabs(dg) < kTiny) return false;
    const double step = g / dg;
    chi -= step;
    if (std::fabs(step) < kConvergence) break;
  }
  const double theta = ThetaFromChi(linearity, chi);
  const double s = std::sin(theta);
  const double delta = s > kTiny ? (theta / s - 1) * PupilPolynomial(e, theta) : 0.0;
  *origin = c + delta * o;
  *direction = (std::cos(theta) * o + s * (lambda_vec / lambda)).normalized();
  return true;
}

void Cahvore::Linearize(double* fx, double* fy, double* cx, double* cy) const {
  *cx = a.dot(h);
  *cy = a.dot(v);
  *fx = a.cross(h).norm();
  *fy = a.cross(v).norm();
}

// ---- CameraModel ---------------------------------------------------------------------------

CameraModel CameraModel::Pinhole(int width, int height, double fx, double fy, double cx, double cy) {
  CameraModel m;
  m.width = width;
  m.height = height;
  m.fx = fx;
  m.fy = fy;
  m.cx = cx;
  m.cy = cy;
  return m;
}

CameraModel CameraModel::FromHorizontalFov(int width, int height, double hfov_deg) {
  const double f = 0.5 * width / std::tan(0.5 * hfov_deg * M_PI / 180.0);
  return Pinhole(width, height, f, f, 0.5 * (width - 1), 0.5 * (height - 1));
}

CameraModel CameraModel::FromCahvore(int width, int height, const Cahvore& model) {
  CameraModel m;
  m.width = width;
  m.height = height;
  m.lens = LensModel::kCahvore;
  m.cahvore = model;
  model.Linearize(&m.fx, &m.fy, &m.cx, &m.cy);
  return m;
}

bool CameraModel::HasDistortion() const {
  if (lens == LensModel::kCahvore) {
    return !cahvore.r.isZero() || !cahvore.e.isZero() || cahvore.linearity != 1.0 ||
           !cahvore.o.isApprox(cahvore.a);
  }
  for (double k : distortion) {
    if (k != 0) return true;
  }
  return lens == LensModel::kEquidistant;
}

Eigen::Matrix3d CameraModel::K() const {
  Eigen::Matrix3d k;
  k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

Eigen::Vector2d CameraModel::ProjectIdeal(const Eigen::Vector3d& p) const {
  return {fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy};
}

bool CameraModel::Project(const Eigen::Vector3d& p, Eigen::Vector2d* pixel) const {
  switch (lens) {
    case LensModel::kPinhole: {
      if (p.z() <= kTiny) return false;
      const Eigen::Vector2d x(p.x() / p.z(), p.y() / p.z());
      if (!RadialMonotonic(distortion, x.squaredNorm())) return false;
      const Eigen::Vector2d xd = DistortRadTan(distortion, x);
      *pixel = {fx * xd.x() + cx, fy * xd.y() + cy};
      return true;
    }
    case LensModel::kEquidistant: {
      const double rho = std::hypot(p.x(), p.y());
      const double theta = std::atan2(rho, p.z());
      if (EquidistantSlope(distortion, theta) <= 0) return false;
      if (rho < kTiny) {
        if (p.z() <= 0) return false;
        *pixel = {cx, cy};
        return true;
      }
      const double scale = EquidistantTheta(distortion, theta) / rho;
      *pixel = {fx * p.x() * scale + cx, fy * p.y() * scale + cy};
      return true;
    }
    case LensModel::kCahvore:
      return cahvore.Project(p, pixel);
  }
  return false;
}

Eigen::Vector3d CameraModel::Unproject(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d xd((pixel.x() - cx) / fx, (pixel.y() - cy) / fy);
  switch (lens) {
    case LensModel::kPinhole: {
      // Fixed-point iteration x = (xd - tangential(x)) / radial(x), as OpenCV's undistortPoints.
      Eigen::Vector2d x = xd;
      for (int i = 0; i < kMaxNewtonIterations; ++i) {
        const Eigen::Vector2d error = DistortRadTan(distortion, x) - xd;
        if (error.norm() < 1e-14) break;
        // One Newton step on the 2x2 Jacobian, estimated by forward differences.
        constexpr double h = 1e-7;
        Eigen::Matrix2d jacobian;
        jacobian.col(0) = (DistortRadTan(distortion, x + Eigen::Vector2d(h, 0)) - xd - error) / h;
        jacobian.col(1) = (DistortRadTan(distortion, x + Eigen::Vector2d(0, h)) - xd - error) / h;
        x -= jacobian.inverse() * error;
      }
      return Eigen::Vector3d(x.x(), x.y(), 1).normalized();
    }
    case LensModel::kEquidistant: {
      const double theta_d = xd.norm();
      if (theta_d < kTiny) return Eigen::Vector3d::UnitZ();
      double theta = theta_d;
      for (int i = 0; i < kMaxNewtonIterations; ++i) {
        const double step =
            (EquidistantTheta(distortion, theta) - theta_d) / EquidistantSlope(distortion, theta);
        theta -= step;
        if (std::fabs(step) < kConvergence) break;
      }
      const double s = std::sin(theta) / theta_d;
      return Eigen::Vector3d(xd.x() * s, xd.y() * s, std::cos(theta)).normalized();
    }
    case LensModel::kCahvore: {
      Eigen::Vector3d origin, direction;
      if (!cahvore.Unproject(pixel, &origin, &direction)) return Eigen::Vector3d::Zero();
      return direction;
    }
  }
  return Eigen::Vector3d::Zero();
}

void CameraModel::UndistortMaps(std::vector<float>* map_x, std::vector<float>* map_y) const {
  const size_t n = static_cast<size_t>(width) * height;
  map_x->assign(n, -1.f);
  map_y->assign(n, -1.f);
  // A far point along each ideal ray: CAHVORE's moving entrance pupil is then negligible.
  constexpr double kFarM = 1000.0;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const Eigen::Vector3d ray((x - cx) / fx, (y - cy) / fy, 1.0);
      Eigen::Vector2d raw;
      if (!Project(kFarM * ray, &raw)) continue;
      if (raw.x() < -0.5 || raw.y() < -0.5 || raw.x() > width - 0.5 || raw.y() > height - 0.5) continue;
      const size_t i = static_cast<size_t>(y) * width + x;
      (*map_x)[i] = static_cast<float>(raw.x());
      (*map_y)[i] = static_cast<float>(raw.y());
    }
  }
}

}  // namespace perch
