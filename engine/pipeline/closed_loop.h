// The closed loop (Sect. IV, and the integration its Sect. V names as future work): a simulated
// vehicle flies the current plan with a tracking error from the scenario's initial state; at the
// vision rate its camera's view updates the perception — the whole pipeline on rendered images
// (`vision`) or confidences synthesised from the scene (`emulated`, as the paper's Sect. IV did)
// — and the planner re-plans as the field changes, until the vehicle has landed (the plan to a
// site flown out, on a surface) or the time limit ends the flight.
//
//   FlightOutcome outcome;
//   Status s = FlyClosedLoop(scenario, options, fly, "out/session", &progress, cancel, &outcome);
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "engine/core/cancel.h"
#include "engine/core/progress.h"
#include "engine/core/status.h"
#include "engine/field/site_selector.h"
#include "engine/pipeline/pipeline_observer.h"
#include "engine/pipeline/pipeline_options.h"
#include "engine/pipeline/run_result.h"
#include "engine/planning/planner.h"
#include "engine/sim/simulator.h"

namespace perch {

struct PlanIteration;

// What a flight reports as it goes (the GUI's Fly: the timeline grows with the flight), on the
// flying thread. Its PipelineObserver part receives the perception's field and scene as a
// replay's observer does (not its progress: the flight's own is the ProgressObserver given).
class FlightObserver : public PipelineObserver {
 public:
  // Each flown frame: its index and time, the camera's true pose, and the rendered image (empty
  // when the flight renders nothing: emulated perception without a session written).
  virtual void OnFlightFrame(int index, double t_s, const Pose& camera_pose, const cv::Mat& image) {}
  // Each planning iteration as it is made, with the height map it was planned on.
  virtual void OnIteration(const PlanIteration& iteration, const HeightGrid& heights) {}
  void OnProgress(double, std::string_view) override {}
};

struct FlyOptions {
  std::string perception = "emulated";  // or "vision"
  int seed = 1;
  // Where the flown frames go as a session (empty: not written; emulated flights then render
  // nothing at all).
  std::string session_folder;
  bool overwrite = false;
  FlightObserver* observer = nullptr;  // may be null
};

// One planning iteration: what the planner was given and what it made.
struct PlanIteration {
  int iteration = 0;
  double t_s = 0;
  std::string trigger;  // "start", "period", "site moved", "support grew"
  std::optional<LandingSite> site;
  double site_support = 0;      // K_T at the site (the field's)
  double interest_support = 0;  // K_T at the interest point (the exploration accumulator's)
  FlatState start;              // the vehicle's state the plan starts from
  // The terminal box the plan was to end in (AimRequest's), world, m.
  Eigen::Vector3d goal_lower_m = Eigen::Vector3d::Zero(), goal_upper_m = Eigen::Vector3d::Zero();
  Plan plan;
};

struct FlightOutcome {
  std::string objective;
  std::vector<PlanIteration> iterations;
  // The plans as flown: plan i from its t0 until flown_until[i] (the next accepted plan's t0, or
  // the flight's end).
  std::vector<PolynomialTrajectory> flown;
  std::vector<double> flown_until;
  bool landed = false;
  bool landed_safely = false;  // against the ground truth, for the run's vehicle
  std::string end;             // why the flight ended
  Eigen::Vector3d touchdown_m = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  double duration_s = 0;       // from the start to touchdown (or the time limit)
  double path_length_m = 0;    // of the flown plans
  double total_jerk = 0;       // J1 of the flown plans (Table I's "total jerk", paper-notes)
  double site_to_target_m = std::numeric_limits<double>::quiet_NaN();  // horizontal, touchdown to interest point
  std::vector<double> replan_ms;  // per iteration
  int frames = 0;                 // perception frames
  RunResult perception;           // the pipeline's outcome: report, field, scene
};

// Flies `scenario` (it must have a closed_loop block). `options`: the run's, from
// OptionsForSession of the scenario's session and whatever overrides them.
Status FlyClosedLoop(const sim::Scenario& scenario, const PipelineOptions& options, const FlyOptions& fly,
                     ProgressObserver* progress, const CancelToken& cancel, FlightOutcome* outcome);

// The options a flight on `scenario` starts from: the built-in defaults with what its session
// would say (sim::ScenarioSession).
PipelineOptions OptionsForScenario(const sim::Scenario& scenario);

}  // namespace perch
