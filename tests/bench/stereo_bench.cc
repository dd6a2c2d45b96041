// The SAD 5x5 matcher against OpenCV's StereoBM on the same 752 x 480 pair, 64 disparities, in
// the same run, on 1 thread and on every core (the argument: cv::setNumThreads), configured alike: x-Sobel prefilter
// clipped at 63, uniqueness 10 %, left-right check 1 px, no speckle filter, no texture threshold
// (the median and the edge guard, which StereoBM lacks, are off here; Sad5Full has them).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>

#include "engine/sim/simulator.h"
#include "engine/stereo/block_matcher.h"
#include "engine/stereo/stereo_frontend.h"
#include "tests/support/rectified_pair.h"

namespace perch {
namespace {

const testing::RectifiedPair& Pair() {
  static const testing::RectifiedPair pair =
      testing::RenderRectifiedPair(PERCH_SCENARIO_DIR, "box", 2.19, 0.3, 5.0);
  return pair;
}

BlockMatcherOptions LikeStereoBm() {
  BlockMatcherOptions o;
  o.num_disparities = 64;
  o.window = 5;
  o.prefilter_cap = 63;
  o.uniqueness_percent = 10;
  o.lr_max_diff_px = 1;
  o.speckle_window_px = 0;
  o.median_px = 0;
  o.edge_guard = false;
  o.presmooth_sigma_px = 0;  // StereoBM has no such blur
  return o;
}

void BM_PerchSad5(benchmark::State& state) {
  cv::setNumThreads(static_cast<int>(state.range(0)));
  const BlockMatcher matcher(LikeStereoBm());
  cv::Mat disparity;
  for (auto _ : state) {
    matcher.Compute(Pair().left, Pair().right, &disparity);
    benchmark::DoNotOptimize(disparity.data);
  }
}
BENCHMARK(BM_PerchSad5)->Arg(1)->Arg(cv::getNumberOfCPUs())->Unit(benchmark::kMillisecond);

void BM_OpenCvStereoBm(benchmark::State& state) {
  cv::setNumThreads(static_cast<int>(state.range(0)));
  cv::Ptr<cv::StereoBM> bm = cv::StereoBM::create(64, 5);
  bm->setPreFilterType(cv::StereoBM::PREFILTER_XSOBEL);
  bm->setPreFilterCap(63);
  bm->setUniquenessRatio(10);
  bm->setDisp12MaxDiff(1);
  bm->setSpeckleWindowSize(0);
  bm->setTextureThreshold(0);
  cv::Mat disparity;
  for (auto _ : state) {
    bm->compute(Pair().left, Pair().right, disparity);
    benchmark::DoNotOptimize(disparity.data);
  }
}
BENCHMARK(BM_OpenCvStereoBm)->Arg(1)->Arg(cv::getNumberOfCPUs())->Unit(benchmark::kMillisecond);

void BM_PerchSad5Full(benchmark::State& state) {
  cv::setNumThreads(static_cast<int>(state.range(0)));
  const BlockMatcher matcher(BlockMatcherOptions{});  // with speckle removal and the edge guard
  cv::Mat disparity;
  for (auto _ : state) {
    matcher.Compute(Pair().left, Pair().right, &disparity);
    benchmark::DoNotOptimize(disparity.data);
  }
}
BENCHMARK(BM_PerchSad5Full)->Arg(1)->Arg(cv::getNumberOfCPUs())->Unit(benchmark::kMillisecond);

// The matcher's other aggregation (matcher.aggregation = semi_global: OpenCV's SGBM, three
// directions) on the same pair, configured as the StereoBM baseline.
void BM_PerchSemiGlobal(benchmark::State& state) {
  cv::setNumThreads(static_cast<int>(state.range(0)));
  BlockMatcherOptions o = LikeStereoBm();
  o.aggregation = "semi_global";
  const BlockMatcher matcher(o);
  cv::Mat disparity;
  for (auto _ : state) {
    matcher.Compute(Pair().left, Pair().right, &disparity);
    benchmark::DoNotOptimize(disparity.data);
  }
}
BENCHMARK(BM_PerchSemiGlobal)->Arg(1)->Arg(cv::getNumberOfCPUs())->Unit(benchmark::kMillisecond);

// Speckle removal on the pair's raw disparities (the matcher without its post-processing):
// perch's run-length union-find on the float map against cv::filterSpeckles with the
// conversions to and from 1/16 px it needs. Arg 0: perch, 1: OpenCV.
void BM_SpeckleRemoval(benchmark::State& state) {
  cv::setNumThreads(1);
  cv::Mat raw;
  BlockMatcher(LikeStereoBm()).Compute(Pair().left, Pair().right, &raw);
  const BlockMatcherOptions o;
  cv::Mat disparity, fixed, buffer;
  for (auto _ : state) {
    state.PauseTiming();
    raw.copyTo(disparity);
    state.ResumeTiming();
    if (state.range(0) == 0) {
      RemoveSpeckles(o.speckle_window_px, o.speckle_range_px, &disparity);
    } else {
      disparity.convertTo(fixed, CV_16S, 16.0);
      cv::filterSpeckles(fixed, 0, o.speckle_window_px, o.speckle_range_px * 16.0, buffer);
      disparity.setTo(0, fixed == 0);
    }
    benchmark::DoNotOptimize(disparity.data);
  }
}
BENCHMARK(BM_SpeckleRemoval)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace perch

namespace perch {
namespace {

// The whole per-frame front end (undistort, track, select, motion, rectify, match,
// triangulate) on the box flight at 2.19 m: 150 frames rendered once, replayed through one
// StereoFrontEnd so the frame list is warm; one iteration is one frame. Args: threads, and the
// earlier pairs fused into each (StereoOptions::fused_pairs).
void BM_StereoFrontEnd(benchmark::State& state) {
  cv::setNumThreads(static_cast<int>(state.range(0)));
  StereoOptions options;
  options.fused_pairs = static_cast<int>(state.range(1));
  std::string path;
  sim::Scenario box;
  if (!sim::FindScenarioFile("box", {PERCH_SCENARIO_DIR}, &path).ok() || !sim::LoadScenario(path, &box).ok()) {
    state.SkipWithError("no box scenario");
    return;
  }
  const CameraModel camera = CameraModel::FromHorizontalFov(box.width, box.height, box.hfov_deg);
  sim::RenderOptions render;
  render.exposure_dn = box.exposure_dn;
  const sim::Renderer renderer(box.scene, camera, render);
  static std::vector<cv::Mat> frames;
  static std::vector<Pose> poses;
  if (frames.empty()) {
    for (int i = 0; i < 150; ++i) {
      const Pose pose = sim::TrueCameraPose(box, 2.19, (75 + i) / box.rate_hz);
      cv::Mat image;
      renderer.Render(pose, i, &image, nullptr);
      frames.push_back(image);
      poses.push_back(pose);
    }
  }
  StereoFrontEnd front(camera, options, MissionOptions{});
  std::size_t i = 0;
  int pairs = 0;
  std::vector<double> frame_ms, pair_ms;  // per frame, and per frame that made a pair
  std::map<std::string, std::vector<double>> stage_ms;  // per stage, frames with a pair
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    const StereoPair pair = front.Process(static_cast<int>(i), frames[i % frames.size()], poses[i % poses.size()]);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    frame_ms.push_back(ms);
    if (pair.valid) {
      pair_ms.push_back(ms);
      stage_ms["track_ms"].push_back(pair.timings.track_ms);
      stage_ms["motion_ms"].push_back(pair.timings.motion_ms);
      stage_ms["rectify_ms"].push_back(pair.timings.rectify_ms);
      stage_ms["match_ms"].push_back(pair.timings.match_ms);
      stage_ms["fuse_ms"].push_back(pair.timings.fuse_ms);
      stage_ms["triangulate_ms"].push_back(pair.timings.triangulate_ms);
      stage_ms["min_disparity"].push_back(pair.min_disparity_px);
    }
    pairs += pair.valid;
    if (++i % frames.size() == 0) front = StereoFrontEnd(camera, options, MissionOptions{});
  }
  auto median = [](std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  state.counters["pair_share"] = static_cast<double>(pairs) / static_cast<double>(state.iterations());
  state.counters["median_ms"] = median(frame_ms);
  state.counters["pair_median_ms"] = median(pair_ms);
  for (const auto& [stage, samples] : stage_ms) state.counters[stage] = median(samples);
}
BENCHMARK(BM_StereoFrontEnd)
    ->Args({1, 0})
    ->Args({1, 2})
    ->Args({cv::getNumberOfCPUs(), 0})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(150);

}  // namespace
}  // namespace perch
