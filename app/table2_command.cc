// perch table2 --out DIR: the paper's Table II (Sect. V-B) regenerated on simulated flights.
//
// Five rows: `box` at 1.47, 2.19 and 3.34 m with 3 cm depth accuracy at ground level, `building`
// at 6.51 and 10.15 m with 20 cm. Each flight is simulated into DIR/sessions/NAME (a valid session
// already there is reused), replayed with the row's options into DIR/NAME (report.json,
// options.json, cloud.ply), and summarised in DIR/table2.json beside the paper's figures.
//
// Per row the options are the session's (its vehicle and its suggested ground cut-off: 13 cm and
// 20 cm indoors, as in the paper) and differ from them only where the experiment fixes them: the
// target depth accuracy, and a disparity search range that holds the landing target's top (the
// scenario's "box" or "roof" shape) with a quarter of margin — the paper's operators equally
// sized their stereo range to the experiment. Ctrl-C stops it cleanly (exit 130): the rows done
// are complete, the current one is not written, table2.json only when every row is done.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "app/cli_support.h"
#include "app/commands.h"
#include "engine/core/cancel.h"
#include "engine/core/file_util.h"
#include "engine/pipeline/pipeline.h"
#include "engine/sim/simulator.h"

namespace perch::cli {
namespace {

using Json = nlohmann::ordered_json;

struct Row {
  const char* scenario;
  const char* target;  // label of the landing target's shape in the scenario
  double altitude_m, depth_accuracy_m;
  // The paper's figures (Table II): baseline m, reprojection error px, frames visible and
  // successful, FP and FN in per cent (NaN: not given).
  double paper_baseline_m, paper_reprojection_px;
  int paper_visible, paper_successful;
  double paper_fp_percent, paper_fn_percent;
};

const Row kRows[] = {
    {"box", "box", 1.47, 0.03, 0.39, 0.21, 116, 106, 0.028, 39.34},
    {"box", "box", 2.19, 0.03, 0.86, 0.20, 63, 62, 0.046, 43.57},
    {"box", "box", 3.34, 0.03, 2.00, 0.18, 67, 63, 0.0026, 53.14},
    {"building", "roof", 6.51, 0.20, 1.16, 0.28, 337, 325, NAN, NAN},
    {"building", "roof", 10.15, 0.20, 2.28, 0.22, 480, 433, NAN, NAN},
};

std::string RowName(const Row& row) {
  char name[64];
  std::snprintf(name, sizeof name, "%s-%.2f", row.scenario, row.altitude_m);
  return name;
}

Json Number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

// The top of the scenario's landing target: the highest shape with the target's label.
double TargetTopM(const sim::Scenario& scenario, const std::string& label) {
  double top = scenario.scene.ground_z;
  for (const sim::Shape& s : scenario.scene.shapes) {
    if (s.label == label) top = std::max(top, s.max.z());
  }
  return top;
}

// The row's options: the session's (its vehicle, its cut-off), z_acc, and a search range that
// holds the target's top (a whole number of 16-disparity vectors, at least 64).
PipelineOptions RowOptions(const Row& row, const sim::Scenario& scenario, const Session& session) {
  PipelineOptions o = OptionsForSession(session);
  o.mission.depth_accuracy_m = row.depth_accuracy_m;
  const double b_min = o.stereo.MinimumBaselineM(row.altitude_m, session.camera.fx, row.depth_accuracy_m);
  const double range_to_top = row.altitude_m - (TargetTopM(scenario, row.target) - scenario.scene.ground_z);
  const double top_disparity = session.camera.fx * b_min / std::max(range_to_top, 0.1);
  o.stereo.matcher.num_disparities = std::max(64, 16 * static_cast<int>(std::ceil(1.25 * top_disparity / 16)));
  return o;
}

// A session already in `folder` that loads is reused; anything else there is replaced.
// A session that loads and is of this build's schema is reused (an older one lacks the vehicle
// and the mission it would suggest); anything else there is replaced.
Status EnsureSession(const sim::Scenario& scenario, double altitude_m, const std::string& folder,
                     const CancelToken& cancel) {
  if (std::filesystem::exists(std::filesystem::path(folder) / "session.json")) {
    ValidationReport validation;
    const std::optional<Session> session = LoadSession(folder, &validation);
    if (session && session->schema_version == kSessionSchemaVersion) return Status::Ok();
  }
  sim::SimulateOptions options;
  options.altitude_m = altitude_m;
  TerminalProgress progress;
  return sim::SimulateSession(scenario, options, folder, true, &progress, cancel);
}

Json RowJson(const Row& row, const PipelineOptions& options, const RunReport& report) {
  Json out{{"scenario", row.scenario},
           {"altitude_m", row.altitude_m},
           {"num_disparities", options.stereo.matcher.num_disparities},
           {"baseline_m", Number(report.stereo.baseline_m_mean)},
           {"reprojection_error_px", Number(report.stereo.reprojection_error_px_mean)}};
  // The evaluation's figures as report.json has them; its depth_accuracy_m (the median z_acc the
  // maps used) is the row's target, which every pair aimed for.
  out.update(LandingEvaluationJson(report.evaluation));
  out["depth_accuracy_m"] = row.depth_accuracy_m;
  out["paper"] = {{"baseline_m", row.paper_baseline_m},
                  {"reprojection_error_px", row.paper_reprojection_px},
                  {"frames_visible", row.paper_visible},
                  {"frames_successful", row.paper_successful},
                  {"success_rate", static_cast<double>(row.paper_successful) / row.paper_visible},
                  {"fp_rate", Number(row.paper_fp_percent / 100)},
                  {"fn_rate", Number(row.paper_fn_percent / 100)}};
  return out;
}

std::string Percent(const Json& v, int decimals) {
  if (v.is_null()) return "-";
  char s[32];
  std::snprintf(s, sizeof s, "%.*f", decimals, 100 * v.get<double>());
  return s;
}

void PrintTable(const Json& rows) {
  std::printf("\n%-9s %6s | %-13s | %-13s | %-11s | %-11s | %-13s | %-15s | %-13s | %s\n", "scenario", "alt m",
              "baseline m", "repro px", "visible", "successful", "success %", "FP %", "FN %", "best height err m");
  std::printf("%-9s %6s | %-13s | %-13s | %-11s | %-11s | %-13s | %-15s | %-13s |\n", "", "", "ours paper",
              "ours paper", "ours paper", "ours paper", "ours paper", "ours paper", "ours paper");
  for (const Json& r : rows) {
    const Json& p = r["paper"];
    std::printf("%-9s %6.2f | %5.2f  %5.2f | %5.2f  %5.2f | %4d  %4d  | %4d  %4d  | %5s  %5s | %6s  %6s | %5s  %5s | %s\n",
                r["scenario"].get<std::string>().c_str(), r["altitude_m"].get<double>(),
                r["baseline_m"].is_null() ? NAN : r["baseline_m"].get<double>(), p["baseline_m"].get<double>(),
                r["reprojection_error_px"].is_null() ? NAN : r["reprojection_error_px"].get<double>(),
                p["reprojection_error_px"].get<double>(), r["frames_visible"].get<int>(), p["frames_visible"].get<int>(),
                r["frames_successful"].get<int>(), p["frames_successful"].get<int>(), Percent(r["success_rate"], 1).c_str(),
                Percent(p["success_rate"], 1).c_str(), Percent(r["fp_rate"], 3).c_str(), Percent(p["fp_rate"], 3).c_str(),
                Percent(r["fn_rate"], 1).c_str(), Percent(p["fn_rate"], 1).c_str(),
                r["best_point_height_error_m"].is_null() ? "-"
                                                         : std::to_string(r["best_point_height_error_m"].get<double>()).c_str());
  }
}

// One row: simulates (or reuses) its flight and replays it into DIR/NAME, staged (all or nothing).
Status RunRow(const Row& row, const std::string& out, const CancelToken& cancel, Json* row_json) {
  const std::string name = RowName(row);
  std::string path;
  sim::Scenario scenario;
  Status s = sim::FindScenarioFile(row.scenario, sim::DefaultScenarioDirs(), &path);
  if (s.ok()) s = sim::LoadScenario(path, &scenario);
  if (!s.ok()) return s;
  const std::string session_dir = (std::filesystem::path(out) / "sessions" / name).string();
  std::cout << name << ": simulating (or reusing) " << session_dir << "\n";
  if (!(s = EnsureSession(scenario, row.altitude_m, session_dir, cancel)).ok()) return s;
  ValidationReport validation;
  const std::optional<Session> session = LoadSession(session_dir, &validation);
  if (!session) return InvalidArgument(session_dir + ": the simulated session does not load");
  const PipelineOptions options = RowOptions(row, scenario, *session);
  auto folder = BeginRunFolder((std::filesystem::path(out) / name).string());
  if (!folder.ok()) return folder.status();
  std::cout << name << ": replaying with z_acc " << row.depth_accuracy_m << " m, "
            << options.stereo.matcher.num_disparities << " disparities\n";
  Pipeline pipeline(options);
  struct Progress : PipelineObserver {
    TerminalProgress bar;
    void OnProgress(double fraction, std::string_view stage) override { bar.OnProgress(fraction, stage); }
  } observer;
  RunResult result;
  if (!(s = pipeline.Replay(*session, &observer, cancel, &result)).ok()) return s;
  if (!(s = CommitRunFolder(result, folder->get())).ok()) return s;
  *row_json = RowJson(row, options, result.report);
  return Status::Ok();
}

int RunTable2(const std::string& out) {
  std::error_code ec;
  std::filesystem::create_directories(std::filesystem::path(out) / "sessions", ec);
  if (ec) {
    std::cerr << "perch table2: " << out << ": cannot create: " << ec.message() << "\n";
    return kExitFailure;
  }
  CancelToken cancel;
  const InterruptCancels interrupt(cancel);
  Json rows = Json::array();
  for (const Row& row : kRows) {
    Json row_json;
    const Status s = RunRow(row, out, cancel, &row_json);
    if (s.code() == StatusCode::kCancelled && interrupt.interrupted()) {
      std::cerr << "\nperch table2: interrupted at " << RowName(row) << "; the rows before it are complete, "
                << "table2.json is not written\n";
      return kExitInterrupted;
    }
    if (!s.ok()) {
      std::cerr << "perch table2: " << RowName(row) << ": " << s.message() << "\n";
      return kExitFailure;
    }
    rows.push_back(std::move(row_json));
  }
  const std::string table = (std::filesystem::path(out) / "table2.json").string();
  const Status s = WriteFileAtomically(table, Json{{"rows", rows}}.dump(2) + "\n");
  if (!s.ok()) {
    std::cerr << "perch table2: " << s.message() << "\n";
    return kExitFailure;
  }
  PrintTable(rows);
  std::cout << "\nwrote " << table << "\n";
  return kExitOk;
}

}  // namespace

Command AddTable2Command(CLI::App& app) {
  auto out = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand("table2", "Regenerate the paper's Table II (landing-site detection) on simulated flights");
  cmd->add_option("--out", *out, "Output folder: table2.json, one replay folder per row, the simulated sessions")->required();
  return {cmd, [out]() { return RunTable2(*out); }};
}

}  // namespace perch::cli
