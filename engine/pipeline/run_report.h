// The summary of a run, written as report.json: each module's part (its struct and its JSON
// live with the module: stereo_report, landing_report, landing_evaluation, field_report) with
// what the run itself adds — the session, where the work started, the frames skipped and the
// time each stage took.
#pragma once

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "engine/field/field_report.h"
#include "engine/landing/landing_evaluation.h"
#include "engine/landing/landing_report.h"
#include "engine/pipeline/real_checks.h"
#include "engine/session/session.h"
#include "engine/stereo/stereo_report.h"

namespace perch {

struct SkippedFrame {
  int frame = 0;
  std::string reason;  // the decoder's message
};

// The landing plan the run made at its end (RunResult::plan; trajectory.json holds it whole).
struct PlanSummary {
  bool made = false;
  std::string objective;
  bool accepted = false;
  bool to_site = false;  // false: no site, towards the interest point
  std::string refusal;
  double duration_s = 0, j1 = 0, j2 = 0, j3 = 0;
};

struct RunReport {
  std::string session;
  std::string session_name;
  int first_frame = 0;  // MissionOptions::first_frame: the frames before it were only tracked
  int frames_skipped = 0;  // images that could not be decoded (the run went on without them)
  std::vector<SkippedFrame> skipped;  // the first kMaxSkippedListed of them
  StereoReport stereo;
  LandingReport landing;
  LandingEvaluation evaluation;  // against the ground truth, when the session has one
  FieldReport field;
  std::map<std::string, std::vector<double>> timings_ms;  // per stage, one sample per frame
  std::size_t cloud_points = 0;
  PlanSummary plan;
  RealChecks real_checks;  // a real flight against the drone's own measurements (when applicable)
  // The session's: the site and the candidates are also reported in latitude, longitude and
  // altitude when it has one.
  std::optional<GeodeticOrigin> geodetic_origin;

  static constexpr std::size_t kMaxSkippedListed = 100;
};

std::string RunReportToJson(const RunReport& report);

}  // namespace perch
