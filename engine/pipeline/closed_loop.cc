#include "engine/pipeline/closed_loop.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "engine/core/log.h"
#include "engine/pipeline/emulated_perception.h"
#include "engine/pipeline/pipeline.h"
#include "engine/pipeline/run_planning.h"
#include "engine/sim/flight_recorder.h"
#include "engine/sim/random.h"
#include "engine/sim/renderer.h"

namespace perch {
namespace {

// A touchdown within this of the true surface under the vehicle is on it, m.
constexpr double kOnSurfaceM = 0.3;
// The estimator's pose error in vision flights: the simulator's defaults (SimulateOptions).
constexpr double kEstimatorPositionM = 0.02, kEstimatorRotationDeg = 0.5, kEstimatorCorrelationS = 1.0;

// The vehicle's deviation from its plan: first-order Gauss-Markov per axis, reset when a new plan
// starts from where the vehicle is.
class TrackingError {
 public:
  TrackingError(uint64_t seed, double sigma_m, double correlation_s, double dt_s)
      : random_(seed), sigma_(sigma_m), phi_(std::exp(-dt_s / correlation_s)), drive_(std::sqrt(1 - phi_ * phi_)) {}
  const Eigen::Vector3d& value() const { return e_; }
  void Reset() { e_.setZero(); }
  void Advance() {
    for (int a = 0; a < 3; ++a) e_[a] = phi_ * e_[a] + drive_ * sigma_ * random_.Gaussian();
  }

 private:
  sim::Random random_;
  double sigma_, phi_, drive_;
  Eigen::Vector3d e_ = Eigen::Vector3d::Zero();
};

// A plan that holds `state` (before the first plan is accepted).
PolynomialTrajectory Hold(const FlatVector& position, double t0) {
  std::array<Eigen::VectorXd, kFlatAxes> c;
  for (int a = 0; a < kFlatAxes; ++a) c[a] = Eigen::VectorXd::Constant(1, position[a]);
  return PolynomialTrajectory(t0, 1e9, c);
}

bool SameCell(const std::optional<LandingSite>& a, const std::optional<LandingSite>& b) {
  return a && b && a->cell.ix == b->cell.ix && a->cell.iy == b->cell.iy;
}

// Sums over the flown parts of the plans: the path length and J1.
void SummariseFlown(FlightOutcome* out) {
  out->path_length_m = 0;
  out->total_jerk = 0;
  for (std::size_t i = 0; i < out->flown.size(); ++i) {
    const PolynomialTrajectory& p = out->flown[i];
    const double until = std::min(out->flown_until[i], p.tf());
    out->total_jerk += p.JerkCostUntil(until);
    Eigen::Vector3d previous = p.Evaluate(p.t0(), 0).head<3>();
    for (double t = p.t0() + 0.01; t <= until + 1e-9; t += 0.01) {
      const Eigen::Vector3d now = p.Evaluate(t, 0).head<3>();
      out->path_length_m += (now - previous).norm();
      previous = now;
    }
  }
}

}  // namespace

PipelineOptions OptionsForScenario(const sim::Scenario& scenario) {
  CameraModel camera;
  (void)sim::MakeCamera(scenario, sim::SimulateOptions{}, &camera);
  return OptionsForSession(sim::ScenarioSession(scenario, camera, ""));
}

Status FlyClosedLoop(const sim::Scenario& scenario, const PipelineOptions& options, const FlyOptions& fly,
                     ProgressObserver* progress, const CancelToken& cancel, FlightOutcome* out) {
  if (!scenario.closed_loop) return InvalidArgument("scenario '" + scenario.name + "' has no closed_loop block");
  if (fly.perception != "emulated" && fly.perception != "vision") {
    return InvalidArgument("perception '" + fly.perception + "': expected vision or emulated");
  }
  if (!options.mission.interest_point_m) return InvalidArgument("a closed-loop landing needs mission.interest_point_m");
  std::string error;
  if (!options.Check(&error)) return InvalidArgument(error);
  const sim::ClosedLoopSetup& setup = *scenario.closed_loop;
  const Eigen::Vector3d interest = *options.mission.interest_point_m;
  const uint64_t seed = static_cast<uint64_t>(fly.seed);
  *out = FlightOutcome{};
  out->objective = options.planning.objective;

  CameraModel camera;
  Status s = sim::MakeCamera(scenario, sim::SimulateOptions{}, &camera);
  if (!s.ok()) return s;
  char source[200];
  std::snprintf(source, sizeof source, "perch fly %s --objective %s --seed %d --perception %s", scenario.name.c_str(),
                options.planning.objective.c_str(), fly.seed, fly.perception.c_str());
  auto session = std::make_shared<const Session>(sim::ScenarioSession(scenario, camera, source));
  const bool vision = fly.perception == "vision";
  sim::RenderOptions render;
  render.exposure_dn = scenario.exposure_dn;
  std::unique_ptr<sim::FlightRecorder> recorder;
  if (!fly.session_folder.empty()) {
    auto r = sim::FlightRecorder::Begin(scenario, camera, render, fly.session_folder, fly.overwrite, source);
    if (!r.ok()) return r.status();
    recorder = std::move(*r);
  }
  std::optional<sim::Renderer> renderer;
  if (vision && !recorder) renderer.emplace(scenario.scene, camera, render);
  // The truth for the run's vehicle, with the scenario's own idea of a rooftop.
  const sim::SafeMap truth(scenario.scene, options.vehicle.radius_m, scenario.ground_cutoff_m,
                           scenario.planarity_tolerance_m);
  std::optional<EmulatedPerception> emulated;
  if (!vision) {
    emulated.emplace(scenario.scene, truth, camera, options.field.sample_stride_px,
                     options.planning.min_stereo_altitude_m, seed);
  }

  Pipeline pipeline(options);
  s = pipeline.Begin(session, fly.observer, cancel);
  if (!s.ok()) return s;
  const SensorModel sensor(camera, session->camera_from_body, options.field.sample_stride_px,
                           options.planning.min_stereo_altitude_m);
  const Planner planner(options.planning, options.vehicle, sensor);

  const double dt = 1.0 / setup.vision_rate_hz;
  TrackingError tracking(seed * 31 + 7, setup.tracking_error_m, setup.tracking_correlation_s, dt);
  sim::PoseError estimator(seed * 2 + 1, kEstimatorPositionM, kEstimatorRotationDeg, kEstimatorCorrelationS, dt);
  FlatState start;
  start.value << *setup.start_position_m, setup.start_yaw_deg * M_PI / 180.0;
  if (setup.start_velocity_mps) start.rate.head<3>() = *setup.start_velocity_mps;

  Plan current;
  current.trajectory = Hold(start.value, 0.0);
  current.to_site = false;
  bool have_plan = false;
  double planned_end = setup.landing_duration_s;
  double last_plan_t = -1e9, last_support = 0;
  std::optional<LandingSite> last_site;
  std::vector<FieldObservation> observations;
  std::vector<Eigen::Vector3f> points;
  cv::Mat image, depth;
  double t = 0;
  for (int i = 0;; ++i) {
    t = i * dt;
    if (cancel.cancelled()) return Cancelled("flight cancelled at t = " + std::to_string(t) + " s");
    FlatState now;
    now.value = current.trajectory.Evaluate(t, 0);
    now.value.head<3>() += tracking.value();
    now.rate = have_plan ? current.trajectory.Evaluate(t, 1) : start.rate;
    if (current.to_site && t >= current.trajectory.tf()) {
      out->landed = true;  // provisionally: the surface check below
      out->end = "touchdown";
      break;
    }
    if (t > setup.time_limit_s) {
      out->end = "time limit";
      break;
    }
    // What the camera sees from where the vehicle is, tilted as the plan accelerates it (past
    // a plan's end the vehicle hovers, level).
    const Eigen::Vector3d acceleration =
        t <= current.trajectory.tf() ? Eigen::Vector3d(current.trajectory.Evaluate(t, 2).head<3>()) : Eigen::Vector3d::Zero();
    const Pose camera_pose = sensor.CameraPose(BodyState(now.value, acceleration));
    const Pose estimate = estimator.Apply(camera_pose);
    const uint64_t noise_seed = seed * 1000003ULL + static_cast<uint64_t>(i);
    if (recorder) {
      s = recorder->Add(t, camera_pose, estimate, estimator.covariance(), noise_seed,
                        vision || fly.observer ? &image : nullptr);
      if (!s.ok()) return s;
    } else if (vision) {
      renderer->Render(camera_pose, noise_seed, &image, &depth);
    }
    if (fly.observer) fly.observer->OnFlightFrame(i, t, camera_pose, image);
    if (vision) {
      s = pipeline.ProcessImage(i, t, image, estimate);
    } else {
      emulated->Measure(camera_pose, i, &observations, &points);
      s = pipeline.ProcessMeasurements(i, t, observations, points);
    }
    if (!s.ok()) return s;
    ++out->frames;
    estimator.Advance();

    // The site as the field now stands, and whether to re-plan.
    std::optional<LandingSite> site;
    double support = 0;
    const std::shared_ptr<const ConfidenceField> field = pipeline.field();
    std::shared_ptr<const HeightGrid> heights;
    if (field) {
      heights = pipeline.height_grid();
      site = PlanningSite(*field, *heights, options);
      if (site) support = site->cell.support;
    }
    std::string trigger;
    // The last part of a landing is flown out: a re-plan then would push the touchdown later
    // (a plan is never shorter than min_duration_s), and so again at the next one.
    const bool locked = current.to_site && current.trajectory.tf() - t <
                                               std::max(options.planning.final_lock_s, options.planning.min_duration_s);
    if (!have_plan) {
      trigger = "start";
    } else if (!locked && t - last_plan_t >= options.planning.replan_period_s - 1e-9) {
      trigger = "period";
    } else if (!locked && site && !SameCell(site, last_site)) {
      trigger = "site moved";
    } else if (!locked && site && support > last_support * (1 + options.planning.replan_support_change)) {
      trigger = "support grew";
    }
    if (!trigger.empty()) {
      if (!heights) heights = pipeline.height_grid();
      const std::shared_ptr<const ConfidenceField> explore = pipeline.explore_field();
      PlanRequest request;
      request.start = now;
      request.t0 = t;
      request.heights = heights.get();
      request.interest = InformationTarget{interest, explore->kernel_sigma_m(), explore->AtPoint(interest).support};
      AimRequest(site, field.get(), interest, *heights, options.planning, start.value.z(), &request);
      // The arrival of the plan flown now (at first the scenario's landing time), held while the
      // limits allow it.
      request.duration_s = planner.HeldDuration(now, 0.5 * (request.goal_lower + request.goal_upper), planned_end - t);
      PlanIteration iteration;
      iteration.iteration = static_cast<int>(out->iterations.size());
      iteration.t_s = t;
      iteration.trigger = trigger;
      iteration.site = site;
      iteration.site_support = support;
      iteration.interest_support = request.interest->prior_support;
      iteration.start = now;
      iteration.goal_lower_m = request.goal_lower;
      iteration.goal_upper_m = request.goal_upper;
      iteration.plan = planner.MakePlan(request, have_plan ? &current : nullptr);
      out->replan_ms.push_back(iteration.plan.optimise_ms);
      if (iteration.plan.accepted) {
        if (have_plan) out->flown_until.back() = t;
        current = iteration.plan;
        out->flown.push_back(current.trajectory);
        out->flown_until.push_back(current.trajectory.tf());
        have_plan = true;
        tracking.Reset();
        planned_end = current.trajectory.tf();
      } else {
        PERCH_LOG(kWarning, "fly") << "t = " << t << " s: plan refused: " << iteration.plan.refusal;
      }
      last_plan_t = t;
      last_site = site;
      last_support = support;
      if (fly.observer) fly.observer->OnIteration(iteration, *heights);
      out->iterations.push_back(std::move(iteration));
    }
    tracking.Advance();
    // Against the planned landing time; a flight that runs past it stays short of done.
    if (progress) progress->OnProgress(std::clamp(t / std::max(planned_end, 1.0), 0.0, 0.99), "fly");
  }
  out->duration_s = t;
  if (!out->flown_until.empty()) out->flown_until.back() = std::min(out->flown_until.back(), t);
  SummariseFlown(out);
  if (out->landed) {
    const Eigen::Vector3d body = current.trajectory.Evaluate(t, 0).head<3>() + tracking.value();
    const double surface = scenario.scene.TopAt(body.x(), body.y());
    out->touchdown_m = Eigen::Vector3d(body.x(), body.y(), surface);
    out->landed = std::abs(body.z() - options.planning.touchdown_offset_m - surface) <= kOnSurfaceM;
    if (!out->landed) out->end = "the plan ended off the surface";
    out->landed_safely = out->landed && truth.IsSafe(out->touchdown_m);
    out->site_to_target_m = (out->touchdown_m.head<2>() - interest.head<2>()).norm();
  }
  s = pipeline.Finish(&out->perception);
  if (!s.ok()) return s;
  if (recorder) s = recorder->Commit();
  return s;
}

}  // namespace perch
