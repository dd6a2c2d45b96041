// The SAD 5x5 matcher against OpenCV's StereoBM on the same 752 x 480 pair, 64 disparities, in
// the same run, on 1 thread and on every core (the argument: cv::setNumThreads), configured alike: x-Sobel prefilter
// clipped at 63, uniqueness 10 %, left-right check 1 px, no speckle filter, no texture threshold
// (the edge guard, which StereoBM lacks, is off here and measured on its own).
#include <benchmark/benchmark.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>

#include "engine/stereo/block_matcher.h"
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
  o.edge_guard = false;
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

}  // namespace
}  // namespace perch
