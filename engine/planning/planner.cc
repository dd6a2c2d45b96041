#include "engine/planning/planner.h"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <vector>

#include <nlopt.hpp>

namespace perch {
namespace {

// The penalty per m^2 of missing clearance, spread over PlanProblem's clearance samples: a 10 cm
// dip costs about as much as a whole information term gains.
constexpr double kClearanceWeight = 1000.0;
// Re-optimisations a failed check may take, and how each stretches the duration.
constexpr int kMaxRepairs = 4;
constexpr double kStretch = 1.3;

nlopt::algorithm AlgorithmOf(const std::string& name) {
  if (name == "mma") return nlopt::LD_MMA;
  if (name == "slsqp") return nlopt::LD_SLSQP;
  if (name == "bobyqa") return nlopt::LN_BOBYQA;
  return nlopt::LD_LBFGS;
}

// The CPU time this thread has used, ms: the time cap counts the planner's own work, not the
// time a loaded machine keeps it waiting (a wall-clock cap made plans depend on the load).
double ThreadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

// NLopt's callback: counts evaluations, keeps the best point seen (an algorithm that stops on
// a time or evaluation limit, or on round-off, still leaves the best one) and stops the search
// once the thread's CPU time passes `cpu_deadline_ms`.
struct Search {
  const PlanProblem* problem = nullptr;
  int evaluations = 0;
  double best = std::numeric_limits<double>::infinity();
  std::vector<double> best_z;
  double cpu_deadline_ms = std::numeric_limits<double>::infinity();
};

double NloptObjective(const std::vector<double>& z, std::vector<double>& grad, void* data) {
  Search& s = *static_cast<Search*>(data);
  if (s.evaluations > 0 && ThreadCpuMs() > s.cpu_deadline_ms) throw nlopt::forced_stop();
  ++s.evaluations;
  const double f = s.problem->Evaluate(z.data(), grad.empty() ? nullptr : grad.data(), nullptr);
  if (f < s.best) s.best = f, s.best_z = z;
  return f;
}

}  // namespace

Planner::Planner(const PlanningOptions& options, const VehicleOptions& vehicle, const SensorModel& sensor)
    : options_(options), vehicle_(vehicle), sensor_(sensor) {}

double Planner::TimeAtMeanSpeed(const FlatState& start, const Eigen::Vector3d& goal, double share) const {
  const double horizontal = (goal.head<2>() - start.value.head<2>()).norm();
  const double vertical = std::abs(goal.z() - start.value.z());
  return std::max({options_.min_duration_s, horizontal / (share * vehicle_.max_horizontal_speed_mps),
                   vertical / (share * vehicle_.max_vertical_speed_mps)});
}

double Planner::DefaultDuration(const FlatState& start, const Eigen::Vector3d& goal) const {
  if (options_.duration_s > 0) return options_.duration_s;
  // A smooth rest-to-rest polynomial peaks at about twice its mean speed.
  return TimeAtMeanSpeed(start, goal, 0.5);
}

double Planner::HeldDuration(const FlatState& start, const Eigen::Vector3d& goal, double remaining_s) const {
  const double needed = TimeAtMeanSpeed(start, goal, 0.75);
  return remaining_s >= needed ? remaining_s : std::max(needed, DefaultDuration(start, goal));
}

Plan Planner::MakePlan(const PlanRequest& request, const Plan* previous) const {
  const auto started = std::chrono::steady_clock::now();
  const double cpu_started_ms = ThreadCpuMs();
  Plan plan;
  plan.objective = options_.objective;
  plan.algorithm = options_.algorithm;
  plan.to_site = request.to_site;
  ParseObjective(options_.objective, &plan.used);
  if (!request.to_site) {  // J1 and J3 alone
    plan.used = ObjectiveTerms{};
    plan.used.j3 = true;
  }
  if (!request.heights) {
    plan.refusal = "no height map to plan over";
    return plan;
  }
  const Eigen::Vector3d goal = 0.5 * (request.goal_lower + request.goal_upper);
  double duration = request.duration_s > 0 ? request.duration_s : DefaultDuration(request.start, goal);
  double penalty = kClearanceWeight;
  for (int attempt = 0; attempt <= kMaxRepairs; ++attempt) {
    const PlanProblem problem(options_, vehicle_, sensor_, request, plan.used, duration, penalty);
    // The start: the previous plan carried over (a warm start) when it is at least as good on
    // this problem as the least-jerk polynomial, which it need not be — the K steps fall at other
    // times on the shorter interval, and the site may have moved.
    std::vector<double> lower, upper;
    problem.Bounds(&lower, &upper);
    const auto within_bounds = [&](std::vector<double> v) {
      for (std::size_t i = 0; i < v.size(); ++i) v[i] = std::clamp(v[i], lower[i], upper[i]);
      return v;
    };
    std::vector<double> z = within_bounds(problem.MinimumJerkStart());
    double start_cost = problem.Evaluate(z.data(), nullptr, nullptr);
    if (previous && !previous->trajectory.empty() && previous->trajectory.order() == options_.order) {
      std::vector<double> warm = within_bounds(problem.FitTo(previous->trajectory));
      const double warm_cost = problem.Evaluate(warm.data(), nullptr, nullptr);
      if (warm_cost <= start_cost) {
        z = std::move(warm);
        start_cost = warm_cost;
        plan.warm_started = true;
      }
    }
    Search search;
    search.problem = &problem;
    search.best_z = z;
    search.best = start_cost;
    nlopt::opt opt(AlgorithmOf(options_.algorithm), static_cast<unsigned>(problem.size()));
    opt.set_lower_bounds(lower);
    opt.set_upper_bounds(upper);
    opt.set_min_objective(NloptObjective, &search);
    opt.set_maxeval(options_.max_evaluations);
    // The time cap is the whole plan's, repairs included; each attempt gets at least a tenth.
    if (options_.max_time_ms > 0) {
      const double spent_ms = ThreadCpuMs() - cpu_started_ms;
      search.cpu_deadline_ms = ThreadCpuMs() + std::max(0.1 * options_.max_time_ms, options_.max_time_ms - spent_ms);
    }
    opt.set_ftol_rel(1e-8);
    double value = 0;
    try {
      opt.optimize(z, value);
    } catch (const std::exception&) {
      // Round-off and other early stops: the best point seen stands (Search).
    }
    plan.evaluations += search.evaluations;
    plan.trajectory = problem.Trajectory(search.best_z.data());
    problem.Evaluate(search.best_z.data(), nullptr, &plan.terms);
    // Touching the map within two of its cells is its own precision, not a collision.
    plan.feasibility = CheckFeasibility(plan.trajectory, vehicle_, *request.heights, options_.touchdown_offset_m, 0.02,
                                        2 * request.heights->cell_m());
    if (plan.feasibility.ok()) break;
    if (attempt == kMaxRepairs) break;
    ++plan.repairs;
    // Both failures are in the penalty (clearance, and speed and acceleration): weigh it more; a
    // plan too fast for its limits also gets more time.
    if (!plan.feasibility.limits_ok) duration *= kStretch;
    penalty *= 10;
  }
  plan.accepted = plan.feasibility.ok();
  if (!plan.accepted) {
    plan.refusal = "not feasible after " + std::to_string(plan.repairs) + " repairs: " + plan.feasibility.Reason();
  }
  plan.optimise_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  return plan;
}

}  // namespace perch
