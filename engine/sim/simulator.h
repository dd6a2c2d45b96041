// The flight simulator: a scenario (scene, camera, flight, safe-mask parameters; JSON files in
// sessions/scenarios/) becomes a complete session with ground truth. Bit-identical for a seed.
//
//   Scenario scenario;
//   Status s = LoadScenario(FindScenarioFile("box", search_dirs), &scenario);
//   SimulateOptions options;
//   options.altitude_m = 2.19;
//   s = SimulateSession(scenario, options, "flights/box", /*overwrite=*/false, &progress, cancel);
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "engine/core/cancel.h"
#include "engine/core/options.h"
#include "engine/core/progress.h"
#include "engine/core/status.h"
#include "engine/session/camera.h"
#include "engine/session/session.h"
#include "engine/session/vehicle_options.h"
#include "engine/sim/renderer.h"
#include "engine/sim/scene.h"

namespace perch::sim {

// How a closed-loop landing on the scenario begins and runs (the `closed_loop` block; perch fly and
// perch table1): the same initial state, landing duration, vision rate and time limit for every
// objective and seed, as the paper held them (Sect. IV).
struct ClosedLoopSetup {
  // The body's position (world, m: z is its height above the world's origin, not the ground),
  // velocity (m/s) and heading (deg from +x, counter-clockwise) as the landing begins.
  std::optional<Eigen::Vector3d> start_position_m;
  std::optional<Eigen::Vector3d> start_velocity_mps;
  double start_yaw_deg = 0;
  // The time a landing is planned to take from the start, s (re-plans keep its end).
  double landing_duration_s = 40;
  // Perception updates per second (the camera frames perception sees).
  double vision_rate_hz = 10;
  // A flight not landed by then ends unlanded, s.
  double time_limit_s = 120;
  // How far the vehicle strays from its plan: a first-order Gauss-Markov error per axis with this
  // standard deviation (m) and correlation time (s).
  double tracking_error_m = 0.05;
  double tracking_correlation_s = 1.0;

  void VisitFields(OptionsVisitor& v);
  bool Check(std::string* error) const;
};

// How a simulated flight's landing maps are judged (the `evaluation` block; Table II, Sect. V-B):
// the shapes whose top is the landing target — the box, the roof — and which frames see it: the
// indoor rows count a frame when the target's whole top is in the disparity image
// ("whole_target"), the outdoor rows when any part of its safe zone is ("part_of_safe_zone").
struct EvaluationSetup {
  std::string target_label;          // Shape::label of the target's shapes
  std::string visible_when = "whole_target";
};

struct Scenario {
  std::string name;
  std::string description;
  std::string text;  // the scenario file itself: stored with the session's ground truth
  int width = 752, height = 480;
  double hfov_deg = 100;  // the paper's camera: 752 x 480, 100 degrees, 30 Hz
  double rate_hz = 30;
  double exposure_dn = 200;  // grey level of a fully lit albedo-1 surface (auto-exposure's result)
  double altitude_m = 2.0;  // camera height above the ground
  int frames = 300;  // the default frame count; with rate_hz it sets the speed along the path
  std::vector<Eigen::Vector2d> waypoints_m;  // the flown polyline (x, y), constant speed
  double attitude_wobble_deg = 1.0;          // slow roll/pitch oscillation of a hovering MAV
  Eigen::Vector3d suggested_interest_point_m = Eigen::Vector3d::Zero();
  // The vehicle flown (the `vehicle` block; older scenario files gave only its radius, as
  // safe_mask.vehicle_radius_m): the truth's safe zone is made for its radius, and the session
  // records it.
  VehicleOptions vehicle;
  double ground_cutoff_m = 0.20;
  double planarity_tolerance_m = 0.01;
  std::optional<ClosedLoopSetup> closed_loop;  // the `closed_loop` block, when the scenario has one
  std::optional<EvaluationSetup> evaluation;   // the `evaluation` block, when the scenario has one
  // Where on Earth the scenario's world origin is (its `geodetic_origin` block; the session
  // records it, and the export to the vehicle needs it for latitudes and longitudes).
  std::optional<GeodeticOrigin> geodetic_origin;
  Scene scene;
  Scene saturated_patches;  // extra shapes (over-exposed materials) added with the option
};

Status LoadScenario(const std::string& path, Scenario* scenario);
// `name_or_path`: an existing file, or a scenario name looked up as NAME.json in `search_dirs`.
Status FindScenarioFile(const std::string& name_or_path, const std::vector<std::string>& search_dirs,
                        std::string* path);
// Names of the scenarios in the search folders (for --help and messages).
std::vector<std::string> ListScenarios(const std::vector<std::string>& search_dirs);
// Where the programs look for scenario files: $PERCH_SCENARIO_DIR, then share/perch/scenarios
// beside the running executable (build tree and installed layout alike).
std::vector<std::string> DefaultScenarioDirs();

struct SimulateOptions {
  int seed = 1;
  double altitude_m = 0;  // 0: the scenario's
  int frames = 0;         // 0: the scenario's
  // Estimator-like pose errors: first-order Gauss-Markov, stationary standard deviations.
  double position_noise_m = 0.02;
  double rotation_noise_deg = 0.5;
  double noise_correlation_s = 1.0;
  double sensor_noise_dn = 1.0;
  double vignetting = 0.25;
  bool antialias = true;
  bool saturated_patches = false;  // the scenario's over-exposed patches (the paper's Fig. 8d)
  // "pinhole" (none), "radtan:k1,k2,p1,p2[,k3]", "equidistant:k1,k2,k3,k4" or
  // "cahvore:r0,r1,r2,e0,e1,e2,linearity": the lens the frames are rendered through.
  std::string distortion = "pinhole";

  void VisitFields(OptionsVisitor& v);
  bool Check(std::string* error) const;
};

// The camera the scenario and options describe (lens included).
Status MakeCamera(const Scenario& scenario, const SimulateOptions& options, CameraModel* camera);

// Renders the flight and writes the session atomically to `out_folder`.
Status SimulateSession(const Scenario& scenario, const SimulateOptions& options,
                       const std::string& out_folder, bool overwrite, ProgressObserver* progress,
                       const CancelToken& cancel);

// The simulated vehicles' camera mounting, camera_from_body: the body's axes are x forward, y left,
// z up; the camera looks straight down with image x forward and image y to the right.
Pose NadirMounting();

// The true camera pose at time t of the scenario's flight (altitude from `options`).
Pose TrueCameraPose(const Scenario& scenario, double altitude_m, double t_s);

}  // namespace perch::sim
