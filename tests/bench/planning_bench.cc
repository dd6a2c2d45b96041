// One re-plan (Eq. 6 with J1, J2 and J3) on one core, against the rooftop scene's exact height
// map, from three moments of a landing: the approach at 16 m with the street in view, the
// descent over the roof, the last metres above the site. Run beside BM_OpenCvStereoBm (the
// yardstick measured in the same run):
//   build/bin/perch_bench --benchmark_filter='Replan|OpenCvStereoBm/1' --benchmark_repetitions=9
//   BM_Replan/<algorithm>/<order>     0 lbfgs, 1 mma, 2 slsqp, 3 bobyqa; counters: the cost reached
//                                     (lower is better) and the evaluations it took
//   BM_KernelSubsample/<k>            K_P at the site (k 0) and the interest point (k 1) from the
//                                     subsampled ray grid against the full grid: rel_error, the
//                                     worse of two poses that see the target's neighbourhood (where
//                                     only its rim is in view, a sum of ten or so, the sparse grid
//                                     is off by up to a third of that)
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "engine/pipeline/emulated_perception.h"
#include "engine/planning/planner.h"
#include "engine/sim/simulator.h"

namespace perch {
namespace {

struct World {
  World() {
    if (!sim::LoadScenario(std::string(PERCH_SCENARIO_DIR) + "/rooftop.json", &scenario).ok()) std::abort();
    if (!sim::MakeCamera(scenario, sim::SimulateOptions{}, &camera).ok()) std::abort();
    heights = SceneHeightGrid(scenario.scene, 0.1, 30.0);
  }
  sim::Scenario scenario;
  CameraModel camera;
  HeightGrid heights;
};

const World& TheWorld() {
  static const World world;
  return world;
}

// The three moments: where the vehicle is, how fast, and how much the field already knows.
std::vector<PlanRequest> Requests(const World& w, const PlanningOptions& planning) {
  const Eigen::Vector3d site(2.0, 1.2, 8.0);
  const Eigen::Vector3d interest = w.scenario.suggested_interest_point_m;
  struct Moment {
    FlatVector at, rate;
    double site_support, interest_support, duration;
  };
  const Moment moments[] = {{FlatVector(-6, 8, 15.5, 0.2), FlatVector(1.2, -1.0, -0.2, 0), 5, 20, 18},
                            {FlatVector(-1, 4, 11.0, 0.4), FlatVector(0.6, -0.6, -0.5, 0), 40, 200, 9},
                            {FlatVector(1.6, 1.6, 9.2, 0.5), FlatVector(0.1, -0.1, -0.3, 0), 150, 400, 4}};
  std::vector<PlanRequest> out;
  for (const Moment& m : moments) {
    PlanRequest r;
    r.start.value = m.at;
    r.start.rate = m.rate;
    r.duration_s = m.duration;
    r.goal_lower = site + Eigen::Vector3d(-0.15, -0.15, planning.touchdown_offset_m);
    r.goal_upper = site + Eigen::Vector3d(0.15, 0.15, planning.touchdown_offset_m + 0.02);
    r.site = InformationTarget{site, 0.25, m.site_support};
    r.interest = InformationTarget{interest, planning.sigma_explore_m, m.interest_support};
    r.heights = &w.heights;
    out.push_back(r);
  }
  return out;
}

void BM_Replan(benchmark::State& state) {
  const World& w = TheWorld();
  PlanningOptions planning;
  const char* const algorithms[] = {"lbfgs", "mma", "slsqp", "bobyqa"};
  planning.algorithm = algorithms[state.range(0)];
  planning.order = static_cast<int>(state.range(1));
  planning.max_time_ms = 0;  // the evaluation budget, as in a flight
  const SensorModel sensor(w.camera, sim::NadirMounting(), 8, planning.min_stereo_altitude_m);
  const Planner planner(planning, w.scenario.vehicle, sensor);
  const std::vector<PlanRequest> requests = Requests(w, planning);
  double cost = 0, evaluations = 0, refused = 0;
  std::size_t i = 0;
  for (auto _ : state) {
    const Plan plan = planner.MakePlan(requests[i++ % requests.size()], nullptr);
    benchmark::DoNotOptimize(plan.terms.cost);
    cost += plan.terms.cost;
    evaluations += plan.evaluations;
    refused += !plan.accepted;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["cost"] = cost / n;
  state.counters["evaluations"] = evaluations / n;
  state.counters["refused"] = refused / n;
}
BENCHMARK(BM_Replan)->ArgsProduct({{0, 1, 2, 3}, {7}})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Replan)->ArgsProduct({{0}, {5, 9}})->Unit(benchmark::kMillisecond);

void BM_KernelSubsample(benchmark::State& state) {
  const World& w = TheWorld();
  PlanningOptions planning;
  const SensorModel sensor(w.camera, sim::NadirMounting(), 8, planning.min_stereo_altitude_m);
  const bool site = state.range(0) == 0;
  const InformationTarget target = site ? InformationTarget{{2.0, 1.2, 8.0}, 0.25, 0}
                                        : InformationTarget{w.scenario.suggested_interest_point_m, planning.sigma_explore_m, 0};
  const std::vector<FlatVector> poses = site ? std::vector<FlatVector>{{1.5, 1.5, 10.5, 0.3}, {2.2, 1.0, 9.5, 0.1}}
                                             : std::vector<FlatVector>{{2, 0, 12, 0.0}, {2, -8, 16, 0.0}};
  double error = 0;
  int subsample = 1;
  for (auto _ : state) {
    error = 0;
    for (const FlatVector& pose : poses) {
      subsample = sensor.KernelSubsample(target.sigma_m, pose.z() - target.point_m.z());
      const double full = sensor.KernelSum(pose, w.heights, target.point_m, target.sigma_m, 1, nullptr);
      const double sparse = sensor.KernelSum(pose, w.heights, target.point_m, target.sigma_m, subsample, nullptr);
      error = std::max(error, std::abs(sparse - full) / std::max(full, 1e-12));
    }
  }
  state.counters["rel_error"] = error;
  state.counters["subsample"] = subsample;
}
BENCHMARK(BM_KernelSubsample)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace perch
