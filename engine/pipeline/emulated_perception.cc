#include "engine/pipeline/emulated_perception.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace perch {

HeightGrid SceneHeightGrid(const sim::Scene& scene, double cell_m, double margin_m) {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (const sim::Shape& shape : scene.shapes) {
    Eigen::Vector3d centre;
    double radius = 0;
    shape.BoundingSphere(&centre, &radius);
    lo = lo.cwiseMin(centre.head<2>() - Eigen::Vector2d::Constant(radius));
    hi = hi.cwiseMax(centre.head<2>() + Eigen::Vector2d::Constant(radius));
  }
  if (!lo.allFinite()) return HeightGrid(scene.ground_z);
  lo -= Eigen::Vector2d::Constant(margin_m);
  hi += Eigen::Vector2d::Constant(margin_m);
  const int nx = static_cast<int>(std::ceil((hi.x() - lo.x()) / cell_m));
  const int ny = static_cast<int>(std::ceil((hi.y() - lo.y()) / cell_m));
  std::vector<float> heights(static_cast<std::size_t>(nx) * ny);
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      heights[static_cast<std::size_t>(iy) * nx + ix] =
          static_cast<float>(scene.TopAt(lo.x() + (ix + 0.5) * cell_m, lo.y() + (iy + 0.5) * cell_m));
    }
  }
  return HeightGrid(lo, cell_m, nx, ny, std::move(heights), scene.ground_z);
}

EmulatedPerception::EmulatedPerception(const sim::Scene& scene, const sim::SafeMap& safe, const CameraModel& camera,
                                       int stride_px, double min_altitude_m, uint64_t seed, EmulationNoise noise)
    : safe_(safe),
      surface_(SceneHeightGrid(scene, 0.05, 10.0)),
      min_altitude_m_(min_altitude_m),
      random_(seed * 7919 + 17),
      seed_(seed),
      noise_(noise) {
  const int stride = std::max(1, stride_px);
  for (int v = stride / 2; v < camera.height; v += stride) {
    for (int u = stride / 2; u < camera.width; u += stride) rays_.push_back(camera.Unproject(Eigen::Vector2d(u, v)));
  }
}

double EmulatedPerception::PatchValue(const Eigen::Vector3d& p, uint64_t salt) const {
  const auto cell = [&](double v) { return static_cast<uint64_t>(static_cast<int64_t>(std::floor(v / noise_.patch_m)) + (1 << 30)); };
  sim::Random patch((seed_ * 0x9E3779B97F4A7C15ULL + salt * 0xBF58476D1CE4E5B9ULL) ^
                    (cell(p.x()) * 0x100000001B3ULL + cell(p.y())));
  return patch.Uniform();
}

void EmulatedPerception::Measure(const Pose& world_from_camera, int frame, std::vector<FieldObservation>* observations,
                                 std::vector<Eigen::Vector3f>* points) {
  observations->clear();
  points->clear();
  const Eigen::Vector3d c = world_from_camera.translation;
  if (c.z() - surface_.HeightAt(c.x(), c.y()) < min_altitude_m_) return;
  const Eigen::Matrix3d rotation = world_from_camera.rotation.toRotationMatrix();
  HeightGrid::Hit hit;
  for (const Eigen::Vector3d& ray : rays_) {
    const Eigen::Vector3d d = rotation * ray;
    if (!surface_.Cast(c, d, 500.0, &hit)) continue;
    const double range = hit.range;
    const bool safe = safe_.IsSafe(hit.point);
    // The patch's label in this frame, and its confidence (the same in every frame).
    const bool flipped = PatchValue(hit.point, static_cast<uint64_t>(frame) + 1) <
                         std::min(noise_.max_flip, noise_.flip_at_10m * range / 10.0);
    const double confidence =
        (safe != flipped) ? noise_.safe_confidence_min + (1 - noise_.safe_confidence_min) * PatchValue(hit.point, 0) : 0.0;
    const Eigen::Vector3d measured = hit.point + d * (noise_.depth_sigma_per_m2 * range * range * random_.Gaussian());
    observations->push_back({measured, confidence, frame});
    points->push_back(measured.cast<float>());
  }
}

}  // namespace perch
