// The simulator's per-frame costs on one thread: ray casting and shading a 752 x 480 frame of the
// box and building scenarios, and the PNG encoding of that frame (OpenCV's), as a yardstick
// measured in the same run. The whole command is timed by tests/bench/simulate_timing.sh.
#include <benchmark/benchmark.h>

#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "engine/sim/simulator.h"

namespace perch::sim {
namespace {

Scenario LoadOrDie(const char* name) {
  std::string path;
  Scenario scenario;
  if (!FindScenarioFile(name, {PERCH_SCENARIO_DIR}, &path).ok() || !LoadScenario(path, &scenario).ok()) {
    std::abort();
  }
  return scenario;
}

void RenderFrame(benchmark::State& state, const char* name, double altitude_m) {
  const Scenario sc = LoadOrDie(name);
  const CameraModel camera = CameraModel::FromHorizontalFov(sc.width, sc.height, sc.hfov_deg);
  const Renderer renderer(sc.scene, camera, RenderOptions{});
  const SafeMap safe_map(sc.scene, sc.vehicle.radius_m, sc.ground_cutoff_m, sc.planarity_tolerance_m);
  const double duration = (sc.frames - 1) / sc.rate_hz;
  int i = 0;
  cv::Mat image, depth, safe;
  for (auto _ : state) {
    const Pose pose = TrueCameraPose(sc, altitude_m, duration * (i++ % 100) / 100.0);
    renderer.Render(pose, i, &image, &depth, &safe_map, &safe);
    benchmark::DoNotOptimize(image.data);
  }
  state.counters["frames/s"] = benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(RenderFrame, box_2_19m, "box", 2.19)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(RenderFrame, building_6_51m, "building", 6.51)->Unit(benchmark::kMillisecond);

void BM_EncodePng(benchmark::State& state, int strategy) {
  const Scenario sc = LoadOrDie("box");
  const CameraModel camera = CameraModel::FromHorizontalFov(sc.width, sc.height, sc.hfov_deg);
  cv::Mat image;
  Renderer(sc.scene, camera, RenderOptions{}).Render(TrueCameraPose(sc, 2.19, 5.0), 1, &image, nullptr);
  std::vector<unsigned char> out;
  for (auto _ : state) {
    cv::imencode(".png", image, out, {cv::IMWRITE_PNG_COMPRESSION, 1, cv::IMWRITE_PNG_STRATEGY, strategy});
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK_CAPTURE(BM_EncodePng, level1_default, cv::IMWRITE_PNG_STRATEGY_DEFAULT)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_EncodePng, level1_huffman_only, cv::IMWRITE_PNG_STRATEGY_HUFFMAN_ONLY)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace perch::sim
