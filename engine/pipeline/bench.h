// `perch bench`: the whole perception's speed on generated data at 752x480, with same-run
// baselines, as one JSON document (BenchJson):
//
//   {"stages": {NAME: {"median_ms", "p90_ms", "median_ms_all_cores"}},   // NAME as in timing_ms
//    "frame_ms": {"median", "p90"},       // a frame's wall on one thread, evaluation included
//    "replay_fps",                        // frames / wall of the pipelined frame loop, all cores
//    "replan_ms": {"median", "p90"},      // a re-plan on the run's final field
//    "baselines": {"stereo_bm_ms", "klt_ms"},
//    "scaling": {"per_frame_ms_at_100", "per_frame_ms_at_10000", "peak_rss_mb_at_10000"}}
//
// The stages come from a replay of a simulated building session (its frames written to a
// temporary folder, as perch replay reads them, with the truth the evaluation needs), replayed
// once on one thread and once pipelined on every core. The baselines run on one thread on a
// pair from that replay: cv::StereoBM (64 disparities, 5 x 5) on the rectified views and OpenCV's
// pyramidal KLT (calcOpticalFlowPyrLK, the tracker's window and levels) forward over the
// tracker's corner count. The scaling run flies the same building back and forth for
// scaling_frames frames rendered on the fly (nothing on disk, no truth: perception only, the
// stages on one thread while the next frame renders on the other core); per-frame cost is the
// median frame wall over the first and the last hundred frames, and the peak resident memory is
// the process's at its end.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "engine/core/progress.h"
#include "engine/core/status.h"

namespace perch {

struct BenchOptions {
  int frames = 300;            // the replayed session's
  int scaling_frames = 10000;  // the endurance flight's; 0 skips it
  int replans = 9;
  int baseline_repetitions = 15;
};

struct BenchStage {
  double median_ms = 0, p90_ms = 0, median_ms_all_cores = 0;
};

struct BenchResult {
  std::map<std::string, BenchStage> stages;
  double frame_median_ms = 0, frame_p90_ms = 0;
  double replay_fps = 0;
  double replan_median_ms = 0, replan_p90_ms = 0;
  double stereo_bm_ms = 0, klt_ms = 0;
  int scaling_frames = 0;  // 0: not run
  double per_frame_ms_at_100 = 0, per_frame_ms_at_end = 0, peak_rss_mb = 0;
};

// `scenario_dirs`: where the building scenario is found (sim::DefaultScenarioDirs()).
Status RunBench(const BenchOptions& options, const std::vector<std::string>& scenario_dirs, ProgressObserver* progress,
                BenchResult* result);
std::string BenchJson(const BenchResult& result);

}  // namespace perch
