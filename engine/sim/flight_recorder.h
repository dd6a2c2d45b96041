// Writing a simulated flight as a session with ground truth — SimulateSession's scripted
// overflights and the closed loop's flown landings alike: each frame rendered at its true pose,
// its image, true depth and true safe mask written, the estimator's pose (the truth with its
// error) recorded; the session committed atomically at the end.
//
//   auto recorder = FlightRecorder::Begin(scenario, camera, render, "flights/x", false, "perch fly ...");
//   PoseError error(seed, 0.02, 0.5, 1.0, 1.0 / rate);
//   Status s = (*recorder)->Add(t, truth_pose, error.Apply(truth_pose), seed, &image);
//   error.Advance();
//   s = (*recorder)->Commit();
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "engine/core/geometry.h"
#include "engine/core/status.h"
#include "engine/session/session.h"
#include "engine/session/session_writer.h"
#include "engine/sim/random.h"
#include "engine/sim/renderer.h"
#include "engine/sim/simulator.h"

namespace perch::sim {

// The session a flight of `scenario` makes (no frames yet): the camera and its mounting, the
// vehicle the truth is made for, the scenario's mission suggestions, the truth's parameters.
Session ScenarioSession(const Scenario& scenario, const CameraModel& camera, const std::string& source);

// Estimator-like pose errors: first-order Gauss-Markov per axis with stationary standard
// deviations, stepped once per frame of `dt_s`.
class PoseError {
 public:
  PoseError(uint64_t seed, double position_sigma_m, double rotation_sigma_deg, double correlation_s, double dt_s);
  Pose Apply(const Pose& truth) const;
  void Advance();
  // Diagonal 6x6 covariance (position, rotation vector), row-major.
  std::array<double, 36> covariance() const;

 private:
  Random random_;
  double sigma_p_, sigma_r_, phi_, drive_;
  Eigen::Vector3d e_p_, e_r_;
};

class FlightRecorder {
 public:
  static StatusOr<std::unique_ptr<FlightRecorder>> Begin(const Scenario& scenario, const CameraModel& camera,
                                                         const RenderOptions& render, const std::string& out_folder,
                                                         bool overwrite, const std::string& source);
  // Renders frame `timestamp_s` at `truth` (noise seeded by `noise_seed`) and writes it with its
  // truth; the session records `estimate`. `image` (optional) gets the rendered frame.
  Status Add(double timestamp_s, const Pose& truth, const Pose& estimate,
             const std::optional<std::array<double, 36>>& covariance, uint64_t noise_seed, cv::Mat* image = nullptr);
  Status Commit();
  int frames() const { return static_cast<int>(session_.frames.size()); }
  const SafeMap& safe_map() const { return safe_map_; }
  const std::string& folder() const { return out_folder_; }

 private:
  FlightRecorder(const Scenario& scenario, const CameraModel& camera, const RenderOptions& render,
                 std::unique_ptr<SessionFolderWriter> writer, const std::string& out_folder, const std::string& source);

  Renderer renderer_;
  SafeMap safe_map_;
  std::unique_ptr<SessionFolderWriter> writer_;
  std::string out_folder_;
  Session session_;
  GroundTruth truth_;
  cv::Mat image_, depth_, safe_;  // reused frame after frame
};

}  // namespace perch::sim
