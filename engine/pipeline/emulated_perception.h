// The closed loop's stand-in for the camera pipeline, as the paper's Sect. IV emulated its
// perception: "a synthesized rooftop surface with associated landing confidence values". From
// the true camera pose, every stride-th pixel's ray (the grid the field is trained on) is cast
// onto the true scene's surface (a 5 cm height map of it); the point gets a stereo-like depth
// error growing with the square of the range, and a confidence from the truth — safe points
// high, unsafe points zero — with a share of labels flipped that grows with range, as a real
// landing map's errors do. A safe point's confidence belongs to the place, not to the frame
// (fixed per patch of the surface, as the real planarity measure is): independent noise per
// observation would only teach the field's kernel fit to average it away with its widest kernel. Below the sensor model's altitude limit it measures nothing, as the
// camera would not. Deterministic for a seed.
//
// It reads the ground truth by design (the one declared exception): it is the simulated camera.
//
//   EmulatedPerception camera(scenario, vehicle, camera_model, options.field.sample_stride_px, 1.0, seed);
//   camera.Measure(world_from_camera, frame, &observations, &points);
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "engine/core/geometry.h"
#include "engine/field/confidence_field.h"
#include "engine/field/height_grid.h"
#include "engine/session/camera.h"
#include "engine/sim/random.h"
#include "engine/sim/scene.h"

namespace perch {

struct EmulationNoise {
  // Depth error (along the ray) per square metre of range: 0.0005 is 3 cm at 8 m, what a
  // metre of baseline and a quarter-pixel disparity error give with the paper's camera.
  double depth_sigma_per_m2 = 0.0005;
  // Share of labels flipped at 10 m range (it grows in proportion, up to max_flip). A flip takes a
  // whole patch of one frame, as a real landing map errs in blobs: flips independent from point
  // to point would only teach the field's kernel fit to average them away with its widest kernel.
  double flip_at_10m = 0.02;
  double max_flip = 0.15;
  // A safe point's confidence: uniform in [safe_confidence_min, 1], one value per patch of
  // patch_m x patch_m of the surface.
  double safe_confidence_min = 0.6;
  double patch_m = 1.0;
};

class EmulatedPerception {
 public:
  // `safe`: the truth's landing-safe test for the run's vehicle (sim::SafeMap, kept by the caller).
  EmulatedPerception(const sim::Scene& scene, const sim::SafeMap& safe, const CameraModel& camera, int stride_px,
                     double min_altitude_m, uint64_t seed, EmulationNoise noise = {});

  // One frame from the true camera pose: field observations (of `frame`) and world points for
  // the scene model. Both empty when the camera is too low.
  void Measure(const Pose& world_from_camera, int frame, std::vector<FieldObservation>* observations,
               std::vector<Eigen::Vector3f>* points);

 private:
  const sim::SafeMap& safe_;
  HeightGrid surface_;
  std::vector<Eigen::Vector3d> rays_;  // camera frame, unit
  double min_altitude_m_;
  // A value in (0, 1) of the patch holding `p`, the same for the same `salt`.
  double PatchValue(const Eigen::Vector3d& p, uint64_t salt) const;

  sim::Random random_;
  uint64_t seed_;
  EmulationNoise noise_;
};

// The scene's top surface sampled every `cell_m` over its shapes (and a margin), the ground
// elsewhere: a HeightGrid of the truth.
HeightGrid SceneHeightGrid(const sim::Scene& scene, double cell_m, double margin_m);

}  // namespace perch
