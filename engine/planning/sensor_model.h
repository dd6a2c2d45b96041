// The generative sensor model of Sect. III: where the camera would measure from a pose on a
// planned trajectory. The predicted measurement locations R_P are the image grid the field is
// trained on (every stride-th pixel, offset by half a stride, as SampleLandingMap samples the
// landing map), their rays cast onto the scene model's height map (HeightGrid::Cast). The model
// never looks at confidences: only where measurements would land.
//
// The pose: the body at the flat outputs (x, y, z, psi), tilted as a quadrotor must be to
// accelerate (differential flatness: its thrust, along body z, is r'' + g e_z), the camera
// mounted by the session's camera_from_body. The attitude is R = T(b) Rz(psi): the yaw about the
// vertical, then the least rotation T taking e_z to b = (r'' + g e_z) / |r'' + g e_z|. Body axes
// are x forward, y left, z up, so psi = 0 looks along +x; a down-looking camera's mounting turns
// its optical axis to -z. So a camera tilts with the plan: braking, it looks ahead.
//
// Below min_altitude_m above the surface under it a camera predicts nothing: so close there is
// no stereo (the baseline a depth needs would not fit in the view).
//
//   SensorModel sensor(session.camera, session.camera_from_body, field.sample_stride_px, 1.0);
//   BodyState state{plan.Evaluate(t, 0), plan.Evaluate(t, 2).head<3>()};
//   std::vector<Eigen::Vector3d> r_p = sensor.Predict(state, heights);
//   BodyGradient gradient;
//   double k_p = sensor.KernelSum(state, heights, site, sigma_k, 1, &gradient);
#pragma once

#include <vector>

#include <Eigen/Core>

#include "engine/core/geometry.h"
#include "engine/field/height_grid.h"
#include "engine/planning/trajectory.h"
#include "engine/session/camera.h"

namespace perch {

// What the camera's pose follows from: the flat outputs and the acceleration (m/s^2, world).
// A FlatVector alone is a hover (no acceleration, level).
struct BodyState {
  BodyState(const FlatVector& flat_outputs = FlatVector::Zero(),  // NOLINT: a hover converts
            const Eigen::Vector3d& acceleration_mps2 = Eigen::Vector3d::Zero())
      : flat(flat_outputs), acceleration(acceleration_mps2) {}
  FlatVector flat;
  Eigen::Vector3d acceleration;
};
// A derivative with respect to a BodyState: x, y, z, psi, then the acceleration's x, y, z.
using BodyGradient = Eigen::Matrix<double, 7, 1>;
constexpr int kBodyAcceleration = 4;  // the index of the acceleration's first entry

class SensorModel {
 public:
  SensorModel(const CameraModel& camera, const Pose& camera_from_body, int stride_px, double min_altitude_m);

  // world_from_body at the state: position and yaw from the flat outputs, tilt from the thrust.
  static Pose BodyPose(const BodyState& state);
  // world_from_camera at the state.
  Pose CameraPose(const BodyState& state) const;
  // Whether the camera at this state is high enough above the surface to measure.
  bool Measures(const BodyState& state, const HeightGrid& heights) const;
  // R_P: the grid's rays cast on the height map (empty below the altitude limit).
  std::vector<Eigen::Vector3d> Predict(const BodyState& state, const HeightGrid& heights) const;

  // K_P(r_t) = sum over R_P of the field's kernel of width sigma (truncated at 3 sigma, as the
  // field's) and, if `gradient` is given, its derivative with respect to the state (each hit
  // moving on the plane of the cell it lands on). Only the rays whose direction passes within
  // 3 sigma of r_t are cast. `subsample` > 1 casts every subsample-th ray of the grid in both
  // directions and weights each by subsample^2: where the kernel is wide against the rays'
  // spacing on the ground it varies slowly across them (KernelSubsample), and the sum over a
  // sparser grid is the same to within a few per cent (perch_bench's PlanningSubsample).
  double KernelSum(const BodyState& state, const HeightGrid& heights, const Eigen::Vector3d& r_t, double sigma,
                   int subsample, BodyGradient* gradient) const;
  // Where the optical axis meets the scene, and (optional) that point's derivative with respect
  // to the state (columns, in BodyGradient's order). False when it meets nothing in range.
  bool AxisFootprint(const BodyState& state, const HeightGrid& heights, Eigen::Vector3d* point,
                     Eigen::Matrix<double, 3, 7>* jacobian) const;
  // The outline of R_P: the grid's border rays, walked around the image (first row left to right,
  // last column down, last row back, first column up), cast on the height map; empty below the
  // altitude limit. Rays that meet nothing are left out. What the GUI draws as the predicted
  // camera footprint along a plan.
  std::vector<Eigen::Vector3d> Outline(const BodyState& state, const HeightGrid& heights) const;
  // The coarsest subsample whose rays land at most sigma / 2 apart seen from `altitude_m` above
  // the surface (the sparsest grid that still resolves the kernel).
  int KernelSubsample(double sigma, double altitude_m) const;

  int rays() const { return static_cast<int>(rays_.size()); }
  int stride_px() const { return stride_; }

 private:
  // Whether a camera centred at `c` is min_altitude_m above the surface under it.
  bool HighEnough(const Eigen::Vector3d& c, const HeightGrid& heights) const;
  // Casts a camera ray from the camera's pose; false when it meets nothing.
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
