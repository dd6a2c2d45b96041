// The generative sensor model of Sect. III: where the camera would measure from a pose on a
// planned trajectory. The predicted measurement locations R_P are the image grid the field is
// trained on (every stride-th pixel, offset by half a stride, as SampleLandingMap samples the
// landing map), their rays cast onto the scene model's height map (HeightGrid::Cast). The model
// never looks at confidences: only where measurements would land.
//
// The pose: the body at the flat outputs (x, y, z, psi) at level attitude (the tilt a
// quadrotor takes to accelerate is not predicted), the camera mounted by the session's
// camera_from_body. Body axes are x forward, y left, z up, so psi = 0 looks along +x; a
// down-looking camera's mounting turns its optical axis to -z.
//
// Below min_altitude_m above the surface under it a camera predicts nothing: so close there is
// no stereo (the baseline a depth needs would not fit in the view).
//
//   SensorModel sensor(session.camera, session.camera_from_body, field.sample_stride_px, 1.0);
//   std::vector<Eigen::Vector3d> r_p = sensor.Predict(state, heights);
//   FlatVector gradient;
//   double k_p = sensor.KernelSum(state, heights, site, sigma_k, 1, &gradient);
#pragma once

#include <vector>

#include <Eigen/Core>

#include "engine/core/geometry.h"
#include "engine/field/height_grid.h"
#include "engine/planning/trajectory.h"
#include "engine/session/camera.h"

namespace perch {

class SensorModel {
 public:
  SensorModel(const CameraModel& camera, const Pose& camera_from_body, int stride_px, double min_altitude_m);

  // world_from_camera at the flat state (position and yaw of the body).
  Pose CameraPose(const FlatVector& state) const;
  // Whether the camera at this state is high enough above the surface to measure.
  bool Measures(const FlatVector& state, const HeightGrid& heights) const;
  // R_P: the grid's rays cast on the height map (empty below the altitude limit).
  std::vector<Eigen::Vector3d> Predict(const FlatVector& state, const HeightGrid& heights) const;

  // K_P(r_t) = sum over R_P of the field's kernel of width sigma (truncated at 3 sigma, as the
  // field's) and, if `gradient` is given, its derivative with respect to x, y, z, psi (each hit
  // moving on the plane of the cell it lands on). Only the rays whose direction passes within
  // 3 sigma of r_t are cast. `subsample` > 1 casts every subsample-th ray of the grid in both
  // directions and weights each by subsample^2: where the kernel is wide against the rays'
  // spacing on the ground it varies slowly across them (KernelSubsample), and the sum over a
  // sparser grid is the same to within a few per cent (perch_bench's PlanningSubsample).
  double KernelSum(const FlatVector& state, const HeightGrid& heights, const Eigen::Vector3d& r_t, double sigma,
                   int subsample, FlatVector* gradient) const;
  // Where the optical axis meets the scene, and (optional) that point's derivative with respect
  // to x, y, z, psi (columns). False when it meets nothing in range.
  bool AxisFootprint(const FlatVector& state, const HeightGrid& heights, Eigen::Vector3d* point,
                     Eigen::Matrix<double, 3, 4>* jacobian) const;
  // The coarsest subsample whose rays land at most sigma / 2 apart seen from `altitude_m` above
  // the surface (the sparsest grid that still resolves the kernel).
  int KernelSubsample(double sigma, double altitude_m) const;

  int rays() const { return static_cast<int>(rays_.size()); }
  int stride_px() const { return stride_; }

 private:
  // Casts body ray `i` from the camera at `state`; false when it meets nothing.
  bool CastRay(const Pose& world_from_camera, const Eigen::Vector3d& ray_camera, const HeightGrid& heights,
               HeightGrid::Hit* hit, Eigen::Vector3d* direction_world) const;

  CameraModel camera_;
  Pose body_from_camera_;
  int stride_;
  double min_altitude_m_;
  int columns_ = 0, rows_ = 0;          // of the ray grid
  std::vector<Eigen::Vector3d> rays_;   // unit, camera frame, row-major over the grid
  Eigen::Vector3d axis_ = Eigen::Vector3d::UnitZ();  // the optical axis, camera frame
  double focal_px_ = 1;
};

}  // namespace perch
