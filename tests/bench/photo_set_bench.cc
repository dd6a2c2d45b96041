// The photo-set front end's cost per pair and its parts, on synthetic survey photos at the
// 1000 px working width (tests/support/survey_photos.h): SIFT on one photo, matching two
// photos' descriptors (FLANN, ratio test, mutual check), the relative motion, and one whole pair
// through StereoFrontEnd (the current photo's keypoints, matching, verification, rectification,
// SAD matching and triangulation), its stages as counters. BM_OpenCvStereoBm/1 is the same
// run's baseline.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <string>
#include <vector>

#include "engine/stereo/photo_set.h"
#include "engine/stereo/stereo_frontend.h"
#include "tests/support/survey_photos.h"

namespace perch {
namespace {

const testing::SurveyGround& Ground() {
  static const testing::SurveyGround ground;
  return ground;
}

const cv::Mat& PhotoAt(int i) {
  static std::map<int, cv::Mat> photos;
  auto it = photos.find(i);
  if (it == photos.end()) it = photos.emplace(i, Ground().Photo(testing::NadirPose(13.0 * i, 0, 0))).first;
  return it->second;
}

void BM_PhotoFeatures(benchmark::State& state) {
  cv::setNumThreads(1);
  for (auto _ : state) benchmark::DoNotOptimize(DetectPhotoFeatures(PhotoAt(0), PhotoSetOptions{}.max_features));
}
BENCHMARK(BM_PhotoFeatures)->Unit(benchmark::kMillisecond);

void BM_PhotoMatch(benchmark::State& state) {
  cv::setNumThreads(1);
  const PhotoFeatures a = DetectPhotoFeatures(PhotoAt(0), PhotoSetOptions{}.max_features);
  const PhotoFeatures b = DetectPhotoFeatures(PhotoAt(1), PhotoSetOptions{}.max_features);
  std::vector<cv::Point2f> pa, pb;
  std::vector<int> ia, ib;
  for (auto _ : state) MatchPhotoFeatures(a, b, PhotoSetOptions{}.ratio_test, &pa, &pb, &ia, &ib);
  state.counters["matches"] = static_cast<double>(pa.size());
}
BENCHMARK(BM_PhotoMatch)->Unit(benchmark::kMillisecond);

void BM_PhotoMotion(benchmark::State& state) {
  cv::setNumThreads(1);
  const PhotoFeatures a = DetectPhotoFeatures(PhotoAt(0), PhotoSetOptions{}.max_features);
  const PhotoFeatures b = DetectPhotoFeatures(PhotoAt(1), PhotoSetOptions{}.max_features);
  std::vector<cv::Point2f> pa, pb;
  std::vector<int> ia, ib;
  MatchPhotoFeatures(a, b, PhotoSetOptions{}.ratio_test, &pa, &pb, &ia, &ib);
  MotionOptions options;
  options.max_reprojection_error_px = PhotoSetOptions{}.max_reprojection_error_px;
  const MotionEstimator estimator(options);
  for (auto _ : state) benchmark::DoNotOptimize(estimator.Estimate(pa, pb, Ground().camera().K(), 13.0));
}
BENCHMARK(BM_PhotoMotion)->Unit(benchmark::kMillisecond);

// One iteration: photo 1 paired with photo 0 by a fresh front end that already holds photo 0.
void BM_PhotoPair(benchmark::State& state) {
  cv::setNumThreads(static_cast<int>(state.range(0)));
  std::map<std::string, std::vector<double>> stage_ms;
  for (auto _ : state) {
    state.PauseTiming();
    StereoOptions options;
    StereoFrontEnd front(Ground().camera(), options, MissionOptions{}, FrontEndKind::kPhotoSet);
    front.Process(0, PhotoAt(0), testing::NadirPose(0, 0, 0));
    state.ResumeTiming();
    const StereoPair pair = front.Process(1, PhotoAt(1), testing::NadirPose(13.0, 0, 0));
    if (!pair.valid) {
      state.SkipWithError(pair.reject_reason.c_str());
      return;
    }
    stage_ms["features_ms"].push_back(pair.timings.track_ms);
    stage_ms["select_match_ms"].push_back(pair.timings.select_ms);
    stage_ms["motion_ms"].push_back(pair.timings.motion_ms);
    stage_ms["rectify_ms"].push_back(pair.timings.rectify_ms);
    stage_ms["sad_ms"].push_back(pair.timings.match_ms);
    stage_ms["triangulate_ms"].push_back(pair.timings.triangulate_ms);
  }
  for (auto& [stage, samples] : stage_ms) {
    std::nth_element(samples.begin(), samples.begin() + samples.size() / 2, samples.end());
    state.counters[stage] = samples[samples.size() / 2];
  }
}
BENCHMARK(BM_PhotoPair)->Arg(1)->Arg(cv::getNumberOfCPUs())->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace perch
