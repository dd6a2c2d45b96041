// The landing map of one 752 x 480 frame (Sect. II-B), single thread: world points, the Eq. 1
// kernel's statistics from integral images, confidence and labels. The pair: the building flight
// at 6.51 m (the paper's outdoor row), two nadir views 0.67 m apart (z_acc = 20 cm at the ground),
// matched by the SAD 5x5 matcher, so the map sees the holes and edges of a real disparity image.
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>

#include "engine/landing/landing_map.h"
#include "engine/sim/simulator.h"
#include "engine/stereo/block_matcher.h"
#include "tests/support/rectified_pair.h"

namespace perch {
namespace {

constexpr double kAltitudeM = 6.51, kDepthAccuracyM = 0.20, kTimeS = 7.0;

StereoPair BuildingPair() {
  std::string path;
  sim::Scenario scenario;
  StereoPair pair;
  if (!sim::FindScenarioFile("building", {PERCH_SCENARIO_DIR}, &path).ok() || !sim::LoadScenario(path, &scenario).ok()) {
    return pair;
  }
  const CameraModel camera = CameraModel::FromHorizontalFov(scenario.width, scenario.height, scenario.hfov_deg);
  const double baseline = kAltitudeM * kAltitudeM / (camera.fx * kDepthAccuracyM);
  const testing::RectifiedPair views = testing::RenderRectifiedPair(PERCH_SCENARIO_DIR, "building", kAltitudeM, baseline, kTimeS);
  sim::Scenario level = scenario;
  level.attitude_wobble_deg = 0;
  pair.valid = true;
  pair.left = views.left;
  pair.right = views.right;
  BlockMatcherOptions matcher;
  matcher.num_disparities = 128;
  BlockMatcher(matcher).Compute(views.left, views.right, &pair.disparity);
  pair.baseline_m = baseline;
  pair.expected_depth_accuracy_m = kDepthAccuracyM;
  pair.K_rect = camera.K();
  pair.world_from_reference = sim::TrueCameraPose(level, kAltitudeM, kTimeS);
  return pair;
}

void BM_LandingMap(benchmark::State& state) {
  cv::setNumThreads(1);
  static const StereoPair pair = BuildingPair();
  VehicleOptions vehicle;
  vehicle.radius_m = 0.35;  // the building scenario's vehicle
  MissionOptions mission;
  mission.ground_cutoff_m = 1.0;
  LandingMapper mapper(LandingMapOptions{}, vehicle, mission);
  LandingMap map;  // reused, as the pipeline does
  int safe = 0;
  for (auto _ : state) {
    mapper.Compute(pair, &map);
    safe = map.safe_pixels;
    benchmark::DoNotOptimize(map.labels.data);
  }
  state.counters["safe_pixels"] = safe;
  state.counters["valid_pixels"] = cv::countNonZero(pair.disparity);
}
BENCHMARK(BM_LandingMap)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace perch
