// The confidence field's update (Sect. II-C), single thread.
//   BM_FieldUpdate     one frame of about 6,000 observations (752 x 480 sampled every 8 px) into
//                      a field that already holds 50 frames
//   BM_FieldStream     a stream of frames circling over a 30 m square: the median update of
//                      frames 10-110 against frames N-100 .. N, and the field's memory at the
//                      end (it must stay bounded by the area, not grow with N)
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <vector>

#include "engine/core/statistics.h"
#include "engine/field/confidence_field.h"

namespace perch {
namespace {

constexpr double kSigmaM = 0.15;  // what the fit chooses on the building flight at 6.51 m

// One frame's observations: a 94 x 60 grid over a 7 x 4.5 m patch of roof (3.5 m high, a
// centimetre of noise) centred at (cx, cy), confidences in [0, 1].
std::vector<FieldObservation> Frame(double cx, double cy, int frame, std::mt19937* rng) {
  std::normal_distribution<double> noise(0.0, 0.01);
  std::uniform_real_distribution<double> confidence(0.0, 1.0);
  std::vector<FieldObservation> out;
  out.reserve(94 * 60);
  for (int v = 0; v < 60; ++v) {
    for (int u = 0; u < 94; ++u) {
      const Eigen::Vector3d p(cx + (u - 47) * 0.075, cy + (v - 30) * 0.075, 3.5 + noise(*rng));
      out.push_back({p, confidence(*rng), frame});
    }
  }
  return out;
}

FieldOptions Options() {
  FieldOptions o;
  o.kernel_sigma_m = kSigmaM;
  return o;
}

void BM_FieldUpdate(benchmark::State& state) {
  std::mt19937 rng(3);
  ConfidenceField field(Options(), kSigmaM);
  for (int f = 0; f < 50; ++f) field.Add(Frame(0.05 * f, 0.0, f, &rng));
  int f = 50;
  std::vector<std::vector<FieldObservation>> frames;
  for (int k = 0; k < 16; ++k) frames.push_back(Frame(0.05 * (f + k), 0.0, f + k, &rng));
  std::size_t i = 0;
  for (auto _ : state) {
    field.Add(frames[i++ % frames.size()]);
  }
  state.counters["observations"] = static_cast<double>(frames[0].size());
}
BENCHMARK(BM_FieldUpdate)->Unit(benchmark::kMillisecond);

void BM_FieldStream(benchmark::State& state) {
  const int frames = static_cast<int>(state.range(0));
  std::mt19937 rng(5);
  double early = 0, late = 0, memory_mb = 0, nodes = 0;
  for (auto _ : state) {
    ConfidenceField field(Options(), kSigmaM);
    std::vector<double> times_ms(frames);
    for (int f = 0; f < frames; ++f) {
      // Circles of 12 m radius, one every 600 frames (20 s at 30 Hz).
      const double a = 2 * M_PI * f / 600.0;
      const std::vector<FieldObservation> frame = Frame(12 * std::cos(a), 12 * std::sin(a), f, &rng);
      const auto start = std::chrono::steady_clock::now();
      field.Add(frame);
      times_ms[f] = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    }
    const int window = std::min(100, frames / 2);
    early = Median(std::vector<double>(times_ms.begin() + std::min(10, frames - window), times_ms.begin() + std::min(10, frames - window) + window));
    late = Median(std::vector<double>(times_ms.end() - window, times_ms.end()));
    memory_mb = field.memory_bytes() / 1e6;
    nodes = static_cast<double>(field.node_count());
  }
  state.counters["early_ms"] = early;
  state.counters["late_ms"] = late;
  state.counters["late_over_early"] = late / early;
  state.counters["memory_MB"] = memory_mb;
  state.counters["nodes"] = nodes;
}
BENCHMARK(BM_FieldStream)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace perch
