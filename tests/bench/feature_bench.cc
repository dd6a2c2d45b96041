// Feature correspondences for the image-based relative motion (issue 4, deliverable 2): the
// paper's STAR + MSURF are not in Debian's OpenCV, so the candidates are measured here on the
// box flight at 2.19 m (true poses, one thread):
//   0  Shi-Tomasi corners + pyramidal KLT with the forward-backward check (Perch's tracker)
//   1  FAST-9 corners + the same KLT tracking
//   2  ORB (1000 features), brute-force Hamming matching with Lowe's ratio test (0.8)
//   3  AKAZE (MLDB descriptors), matched alike
// Time: features per frame (detection, description or tracking) plus, for the descriptors,
// the matching of each pair. Accuracy: every frame is paired with the one kPairGap frames
// earlier (about the baseline the pair selection picks at this altitude); the correspondences
// go through Perch's MotionEstimator and the counters are the medians of its rotation and
// translation-direction errors against the truth, and of the correspondences per pair.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <memory>
#include <vector>

#include <opencv2/core/utility.hpp>
#include <opencv2/features2d.hpp>

#include "engine/core/geometry.h"
#include "engine/sim/simulator.h"
#include "engine/stereo/motion_estimator.h"
#include "engine/stereo/tracker.h"

namespace perch {
namespace {

constexpr int kFrames = 60;
constexpr int kPairGap = 20;

struct Flight {
  CameraModel camera;
  std::vector<cv::Mat> frames;
  std::vector<Pose> poses;
};

const Flight* BoxFlight() {
  static const Flight* flight = [] {
    std::string path;
    sim::Scenario box;
    if (!sim::FindScenarioFile("box", {PERCH_SCENARIO_DIR}, &path).ok() || !sim::LoadScenario(path, &box).ok()) {
      return static_cast<Flight*>(nullptr);
    }
    auto* f = new Flight{CameraModel::FromHorizontalFov(box.width, box.height, box.hfov_deg), {}, {}};
    sim::RenderOptions render;
    render.exposure_dn = box.exposure_dn;
    const sim::Renderer renderer(box.scene, f->camera, render);
    for (int i = 0; i < kFrames; ++i) {
      const Pose pose = sim::TrueCameraPose(box, 2.19, (120 + i) / box.rate_hz);
      cv::Mat image;
      renderer.Render(pose, i, &image, nullptr);
      f->frames.push_back(image);
      f->poses.push_back(pose);
    }
    return f;
  }();
  return flight;
}

double Median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

struct Correspondences {
  std::vector<cv::Point2f> reference, current;
};

// Tracked features: frame i's ids against frame i - kPairGap's.
class KltMethod {
 public:
  explicit KltMethod(const std::string& detector) {
    TrackerOptions options;
    options.detector = detector;
    tracker_ = std::make_unique<FeatureTracker>(options);
  }
  void AddFrame(const cv::Mat& image) { frames_.push_back(tracker_->Track(image)); }
  Correspondences Pair(int reference, int current) const {
    Correspondences c;
    for (const auto& [id, p] : frames_[current].points) {
      auto it = frames_[reference].points.find(id);
      if (it == frames_[reference].points.end()) continue;
      c.reference.push_back(it->second);
      c.current.push_back(p);
    }
    return c;
  }

 private:
  std::unique_ptr<FeatureTracker> tracker_;
  std::vector<TrackedFrame> frames_;
};

// Descriptors matched pair by pair.
class DescriptorMethod {
 public:
  explicit DescriptorMethod(cv::Ptr<cv::Feature2D> features) : features_(std::move(features)) {}
  void AddFrame(const cv::Mat& image) {
    keypoints_.emplace_back();
    descriptors_.emplace_back();
    features_->detectAndCompute(image, cv::noArray(), keypoints_.back(), descriptors_.back());
  }
  Correspondences Pair(int reference, int current) const {
    Correspondences c;
    std::vector<std::vector<cv::DMatch>> matches;
    cv::BFMatcher matcher(cv::NORM_HAMMING);
    matcher.knnMatch(descriptors_[current], descriptors_[reference], matches, 2);
    for (const auto& m : matches) {
      if (m.size() < 2 || m[0].distance > 0.8f * m[1].distance) continue;
      c.current.push_back(keypoints_[current][m[0].queryIdx].pt);
      c.reference.push_back(keypoints_[reference][m[0].trainIdx].pt);
    }
    return c;
  }

 private:
  cv::Ptr<cv::Feature2D> features_;
  std::vector<std::vector<cv::KeyPoint>> keypoints_;
  std::vector<cv::Mat> descriptors_;
};

template <typename Method>
void RunMethod(benchmark::State& state, const std::function<Method()>& make) {
  cv::setNumThreads(1);
  const Flight* flight = BoxFlight();
  if (!flight) {
    state.SkipWithError("no box scenario");
    return;
  }
  const MotionEstimator estimator(MotionOptions{});
  std::vector<double> frame_ms, rotation_deg, direction_deg, counts;
  for (auto _ : state) {
    Method method = make();
    for (int i = 0; i < kFrames; ++i) {
      const auto start = std::chrono::steady_clock::now();
      method.AddFrame(flight->frames[i]);
      Correspondences c;
      if (i >= kPairGap) c = method.Pair(i - kPairGap, i);
      frame_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
      if (i < kPairGap) continue;
      state.PauseTiming();
      counts.push_back(static_cast<double>(c.current.size()));
      const Pose truth = flight->poses[i].Inverse() * flight->poses[i - kPairGap];  // current_from_reference
      auto motion = estimator.Estimate(c.reference, c.current, flight->camera.K(), truth.translation.norm());
      if (motion.ok()) {
        rotation_deg.push_back(RotationAngleDeg(motion->rotation, truth.rotation));
        direction_deg.push_back(std::acos(std::clamp(motion->translation.normalized().dot(truth.translation.normalized()), -1.0, 1.0)) * 180 / M_PI);
      }
      state.ResumeTiming();
    }
  }
  state.counters["ms_per_frame"] = Median(frame_ms);
  state.counters["rotation_err_deg"] = Median(rotation_deg);
  state.counters["direction_err_deg"] = Median(direction_deg);
  state.counters["correspondences"] = Median(counts);
  state.counters["pairs_estimated"] = static_cast<double>(rotation_deg.size()) / static_cast<double>(state.iterations());
}

void BM_Features(benchmark::State& state) {
  switch (state.range(0)) {
    case 0: return RunMethod<KltMethod>(state, [] { return KltMethod("shi-tomasi"); });
    case 1: return RunMethod<KltMethod>(state, [] { return KltMethod("fast"); });
    case 2: return RunMethod<DescriptorMethod>(state, [] { return DescriptorMethod(cv::ORB::create(1000)); });
    default: return RunMethod<DescriptorMethod>(state, [] { return DescriptorMethod(cv::AKAZE::create()); });
  }
}
BENCHMARK(BM_Features)->ArgName("method")->DenseRange(0, 3)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace perch
