#include "engine/pipeline/bench.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "engine/core/clock.h"
#include "engine/core/json_number.h"
#include "engine/core/serial_worker.h"
#include "engine/core/statistics.h"
#include "engine/pipeline/pipeline.h"
#include "engine/session/image_io.h"
#include "engine/sim/flight_recorder.h"
#include "engine/sim/renderer.h"
#include "engine/sim/simulator.h"

namespace perch {
namespace {

namespace fs = std::filesystem;

// A scratch folder removed with everything in it when the bench ends.
class ScratchFolder {
 public:
  ScratchFolder() {
    std::string pattern = (fs::temp_directory_path() / "perch-bench-XXXXXX").string();
    if (mkdtemp(pattern.data())) path_ = pattern;
  }
  ~ScratchFolder() {
    std::error_code ec;
    if (!path_.empty()) fs::remove_all(path_, ec);
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// The process's peak resident set since the last ResetPeakMemory, MB (Linux).
double PeakResidentMb() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::atof(line.c_str() + 6) / 1024.0;
  }
  return 0;
}
void ResetPeakMemory() { std::ofstream("/proc/self/clear_refs") << "5"; }

// The views of one stereo pair in the middle of the run, for the baselines.
struct PairCatcher : PipelineObserver {
  int wanted = 0;
  cv::Mat left, right;
  void OnFrame(const FrameResult& frame) override {
    if (left.empty() && frame.stereo && frame.stereo->valid && frame.index >= wanted) {
      left = frame.stereo->left.clone();
      right = frame.stereo->right.clone();
    }
  }
};

template <typename Work>
double MedianMs(int repetitions, Work&& work) {
  std::vector<double> ms;
  for (int i = 0; i < repetitions; ++i) {
    const auto start = std::chrono::steady_clock::now();
    work();
    ms.push_back(MillisecondsSince(start));
  }
  return Median(std::move(ms));
}

// StereoBM on the pair's rectified views and KLT between two consecutive frames, one thread.
Status MeasureBaselines(const Session& session, const PairCatcher& pair, const PipelineOptions& options,
                        int repetitions, BenchResult* result) {
  if (pair.left.empty()) return Internal("bench: the replay made no stereo pair to time the baselines on");
  cv::Mat a, b;
  const int k = std::clamp(pair.wanted, 0, static_cast<int>(session.frames.size()) - 2);
  Status s = DecodeImage((fs::path(session.folder) / session.frames[k].image).string(), true, &a);
  if (s.ok()) s = DecodeImage((fs::path(session.folder) / session.frames[k + 1].image).string(), true, &b);
  if (!s.ok()) return s;
  const int previous_threads = cv::getNumThreads();
  cv::setNumThreads(1);
  cv::Mat disparity;
  const cv::Ptr<cv::StereoBM> bm = cv::StereoBM::create(64, 5);
  result->stereo_bm_ms = MedianMs(repetitions, [&] { bm->compute(pair.left, pair.right, disparity); });
  const TrackerOptions& tracker = options.stereo.tracker;
  std::vector<cv::Point2f> corners, next;
  cv::goodFeaturesToTrack(a, corners, tracker.max_features, tracker.quality_level, tracker.min_distance_px);
  std::vector<unsigned char> found;
  std::vector<float> error;
  const cv::Size window(tracker.klt_window_px, tracker.klt_window_px);
  result->klt_ms = MedianMs(repetitions, [&] {
    cv::calcOpticalFlowPyrLK(a, b, corners, next, found, error, window, tracker.pyramid_levels);
  });
  cv::setNumThreads(previous_threads);
  return Status::Ok();
}

// One thread, then every core; the second's result is kept (for the re-plans).
Status MeasureStages(const Session& session, PairCatcher* pair, RunResult* kept, BenchResult* result) {
  PipelineOptions one = OptionsForSession(session);
  one.run.threads = 1;
  RunResult single;
  pair->wanted = static_cast<int>(session.frames.size()) / 2;
  Status s = Pipeline(one).Replay(session, pair, CancelToken(), &single);
  if (!s.ok()) return s;
  for (const auto& [stage, samples] : single.report.timings_ms) {
    if (stage == "wall" || stage == "other" || samples.size() < 2) continue;  // per frame only
    result->stages[stage].median_ms = Median(samples);
    result->stages[stage].p90_ms = Percentile(samples, 0.9);
  }
  const std::vector<double>& wall = single.report.timings_ms.at("wall");
  result->frame_median_ms = Median(wall);
  result->frame_p90_ms = Percentile(wall, 0.9);

  PipelineOptions all = OptionsForSession(session);
  all.run.threads = 0;
  Pipeline pipeline(all);
  s = pipeline.Begin(session, nullptr, CancelToken());
  if (!s.ok()) return s;
  const auto start = std::chrono::steady_clock::now();
  const int frames = static_cast<int>(session.frames.size());
  for (int i = pipeline.first_frame(); s.ok() && i < frames; ++i) s = pipeline.ProcessFrame(i);
  if (s.ok()) s = pipeline.Finish(kept);  // waits for the last frames' later stages
  const double loop_s = MillisecondsSince(start) / 1000.0;
  if (!s.ok()) return s;
  result->replay_fps = frames / loop_s;
  for (const auto& [stage, samples] : kept->report.timings_ms) {
    auto it = result->stages.find(stage);
    if (it != result->stages.end()) it->second.median_ms_all_cores = Median(samples);
  }
  return Status::Ok();
}

Status MeasureReplans(const RunResult& run, int replans, BenchResult* result) {
  if (!run.field || !run.plan_start || !run.scene) return Internal("bench: the replay built no field to plan on");
  const HeightGrid heights = run.scene->MakeHeightGrid(run.options.mission.ground_level_m);
  std::vector<double> ms;
  for (int i = 0; i < replans; ++i) {
    const auto start = std::chrono::steady_clock::now();
    const StatusOr<RunPlan> plan = PlanOnRun(*run.field, run.explore.get(), heights, *run.plan_start, run.options);
    ms.push_back(MillisecondsSince(start));
    if (!plan.ok()) return plan.status();
  }
  result->replan_median_ms = Median(ms);
  result->replan_p90_ms = Percentile(ms, 0.9);
  return Status::Ok();
}

// The building flown back and forth for `frames` frames, rendered on the fly: the next frame
// renders on a worker while the pipeline (one thread) processes this one.
Status MeasureScaling(const sim::Scenario& scenario, int frames, ProgressObserver* progress, BenchResult* result) {
  CameraModel camera;
  Status s = sim::MakeCamera(scenario, sim::SimulateOptions{}, &camera);
  if (!s.ok()) return s;
  auto session = std::make_shared<const Session>(sim::ScenarioSession(scenario, camera, "perch bench"));
  sim::RenderOptions render;
  render.exposure_dn = scenario.exposure_dn;
  const sim::Renderer renderer(scenario.scene, camera, render);
  const double dt = 1.0 / scenario.rate_hz;
  sim::PoseError estimator(3, 0.02, 0.5, 1.0, dt);
  PipelineOptions options = OptionsForSession(*session);
  options.run.threads = 1;
  ResetPeakMemory();
  Pipeline pipeline(options);
  s = pipeline.Begin(session, nullptr, CancelToken());
  if (!s.ok()) return s;
  std::vector<double> frame_ms;
  cv::Mat images[2];
  Pose truth[2];
  auto render_frame = [&](int i) {
    truth[i % 2] = sim::TrueCameraPose(scenario, scenario.altitude_m, i * dt);
    renderer.Render(truth[i % 2], 1000003ULL + i, &images[i % 2], nullptr);
  };
  SerialWorker render_worker;
  render_frame(0);
  for (int i = 0; s.ok() && i < frames; ++i) {
    render_worker.Wait();  // frame i is rendered
    if (i + 1 < frames) render_worker.Submit([&render_frame, i] { render_frame(i + 1); });
    const auto start = std::chrono::steady_clock::now();
    s = pipeline.ProcessImage(i, i * dt, images[i % 2], estimator.Apply(truth[i % 2]));
    frame_ms.push_back(MillisecondsSince(start));
    estimator.Advance();
    if (progress && i % 50 == 0) progress->OnProgress(0.2 + 0.8 * i / frames, "scaling");
  }
  render_worker.Wait();
  if (!s.ok()) return s;
  result->peak_rss_mb = PeakResidentMb();
  RunResult done;
  s = pipeline.Finish(&done);
  if (!s.ok()) return s;
  const int n = std::min(100, frames);
  result->scaling_frames = frames;
  result->per_frame_ms_at_100 = Median(std::vector<double>(frame_ms.begin(), frame_ms.begin() + n));
  result->per_frame_ms_at_end = Median(std::vector<double>(frame_ms.end() - n, frame_ms.end()));
  return Status::Ok();
}

}  // namespace

Status RunBench(const BenchOptions& options, const std::vector<std::string>& scenario_dirs, ProgressObserver* progress,
                BenchResult* result) {
  if (options.frames < 60) return InvalidArgument("--frames " + std::to_string(options.frames) + ": at least 60");
  if (options.scaling_frames != 0 && options.scaling_frames < 200) {
    return InvalidArgument("--scaling-frames " + std::to_string(options.scaling_frames) + ": 0 or at least 200");
  }
  std::string path;
  sim::Scenario scenario;
  Status s = sim::FindScenarioFile("building", scenario_dirs, &path);
  if (s.ok()) s = sim::LoadScenario(path, &scenario);
  if (!s.ok()) return s;
  const ScratchFolder scratch;
  if (scratch.path().empty()) return IoError("bench: cannot make a scratch folder in " + fs::temp_directory_path().string());
  const std::string folder = (fs::path(scratch.path()) / "building").string();
  sim::SimulateOptions simulate;
  simulate.frames = options.frames;
  if (progress) progress->OnProgress(0, "simulate");
  s = sim::SimulateSession(scenario, simulate, folder, false, nullptr, CancelToken());
  if (!s.ok()) return s;
  ValidationReport validation;
  const std::optional<Session> session = LoadSession(folder, &validation);
  if (!session) return Internal("bench: the simulated session does not load");
  if (progress) progress->OnProgress(0.1, "replay");
  PairCatcher pair;
  RunResult run;
  if (!(s = MeasureStages(*session, &pair, &run, result)).ok()) return s;
  if (progress) progress->OnProgress(0.2, "baselines");
  if (!(s = MeasureBaselines(*session, pair, run.options, options.baseline_repetitions, result)).ok()) return s;
  if (!(s = MeasureReplans(run, options.replans, result)).ok()) return s;
  run = RunResult();  // its cloud and field would count in the scaling run's memory
  if (options.scaling_frames > 0) s = MeasureScaling(scenario, options.scaling_frames, progress, result);
  if (progress && s.ok()) progress->OnProgress(1, "done");
  return s;
}

std::string BenchJson(const BenchResult& r) {
  using Json = nlohmann::ordered_json;
  Json stages = Json::object();
  for (const auto& [name, stage] : r.stages) {
    stages[name] = {{"median_ms", JsonNumber(stage.median_ms)},
                    {"p90_ms", JsonNumber(stage.p90_ms)},
                    {"median_ms_all_cores", JsonNumber(stage.median_ms_all_cores)}};
  }
  Json doc = {{"stages", stages},
              {"frame_ms", {{"median", JsonNumber(r.frame_median_ms)}, {"p90", JsonNumber(r.frame_p90_ms)}}},
              {"replay_fps", JsonNumber(r.replay_fps)},
              {"replan_ms", {{"median", JsonNumber(r.replan_median_ms)}, {"p90", JsonNumber(r.replan_p90_ms)}}},
              {"baselines", {{"stereo_bm_ms", JsonNumber(r.stereo_bm_ms)}, {"klt_ms", JsonNumber(r.klt_ms)}}}};
  if (r.scaling_frames > 0) {
    doc["scaling"] = {{"frames", r.scaling_frames},
                      {"per_frame_ms_at_100", JsonNumber(r.per_frame_ms_at_100)},
                      {"per_frame_ms_at_" + std::to_string(r.scaling_frames), JsonNumber(r.per_frame_ms_at_end)},
                      {"peak_rss_mb_at_" + std::to_string(r.scaling_frames), JsonNumber(r.peak_rss_mb)}};
  }
  return doc.dump(2) + "\n";
}

}  // namespace perch
