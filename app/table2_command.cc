// perch table2 --out DIR [--seeds N] [--first-seed K] [--frames F] [--rows NAME,...] [--method SPEC]
// The paper's Table II (Sect. V-B) regenerated on simulated flights, over seeds.
//
// Five rows: `box` at 1.47, 2.19 and 3.34 m with 3 cm depth accuracy at ground level, `building`
// at 6.51 and 10.15 m with 20 cm. Each row is flown with N seeds from K: each flight simulated
// into DIR/sessions/NAME-sSEED (a valid session already there is reused), replayed into
// DIR/runs/NAME-sSEED (report.json, options.json, cloud.ply), and the row's figures summarised
// in DIR/table2.json as the mean and the standard deviation over the seeds, in two measures
// (engine/landing/landing_evaluation.h): `paper`, Table II's own definitions, and `strict`.
//
// Per row the options are the session's (its vehicle and its suggested ground cut-off: 13 cm and
// 20 cm indoors, as in the paper) and differ from them only where the experiment fixes them:
// the target depth accuracy. Nothing of the truth enters a run: the stereo search range follows
// the sparse tracks (StereoOptions). `--method` takes the method's additions off (paper) or
// back on (pipeline_options.h). Ctrl-C stops it cleanly (exit 130): the flights done are
// complete, the current one is not written, table2.json only when every flight is done.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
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
#include "engine/session/image_io.h"
#include "engine/sim/simulator.h"

namespace perch::cli {
namespace {

using Json = nlohmann::ordered_json;

struct Row {
  const char* scenario;
  double altitude_m, depth_accuracy_m;
  // The paper's figures (Table II): baseline m, reprojection error px, frames visible and
  // successful, FP and FN in per cent (NaN: not given).
  double paper_baseline_m, paper_reprojection_px;
  int paper_visible, paper_successful;
  double paper_fp_percent, paper_fn_percent;
};

const Row kRows[] = {
    {"box", 1.47, 0.03, 0.39, 0.21, 116, 106, 0.028, 39.34},
    {"box", 2.19, 0.03, 0.86, 0.20, 63, 62, 0.046, 43.57},
    {"box", 3.34, 0.03, 2.00, 0.18, 67, 63, 0.0026, 53.14},
    {"building", 6.51, 0.20, 1.16, 0.28, 337, 325, NAN, NAN},
    {"building", 10.15, 0.20, 2.28, 0.22, 480, 433, NAN, NAN},
};

struct Table2Args {
  std::string out;
  int seeds = 3;
  int first_seed = 11;
  int frames = 0;  // 0: the scenario's
  std::vector<std::string> rows;  // empty: all
  std::string method = "default";
};

std::string RowName(const Row& row) {
  char name[64];
  std::snprintf(name, sizeof name, "%s-%.2f", row.scenario, row.altitude_m);
  return name;
}

// The flight's folder name: the row, the seed, and the frame count when it is not the scenario's.
std::string FlightName(const Row& row, int seed, int frames) {
  return RowName(row) + "-s" + std::to_string(seed) + (frames > 0 ? "-f" + std::to_string(frames) : "");
}

Json Number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

// Whether the scenario stored with the session's truth names its landing target (sessions
// simulated before the evaluation block do not).
bool TruthNamesTarget(const Session& session) {
  std::string path;
  sim::Scenario stored;
  return session.ground_truth && ResolveInsideFolder(session.folder, session.ground_truth->scene, &path).ok() &&
         sim::LoadScenario(path, &stored).ok() && stored.evaluation.has_value();
}

// A session in `folder` that loads, is of this build's schema and whose truth names its landing
// target is reused; anything else there is simulated again.
Status EnsureSession(const sim::Scenario& scenario, const Row& row, int seed, int frames, const std::string& folder,
                     const CancelToken& cancel) {
  if (std::filesystem::exists(std::filesystem::path(folder) / "session.json")) {
    ValidationReport validation;
    const std::optional<Session> session = LoadSession(folder, &validation);
    if (session && session->schema_version == kSessionSchemaVersion && TruthNamesTarget(*session)) return Status::Ok();
  }
  sim::SimulateOptions options;
  options.altitude_m = row.altitude_m;
  options.seed = seed;
  options.frames = frames;
  TerminalProgress progress;
  return sim::SimulateSession(scenario, options, folder, true, &progress, cancel);
}

// One flight's figures by name ("paper.fn_rate", "stereo.baseline_m", ...).
using Figures = std::map<std::string, double>;

Figures FlightFigures(const RunReport& report) {
  const LandingEvaluation& e = report.evaluation;
  const StereoReport& s = report.stereo;
  Figures f{{"paper.frames_visible", e.paper.frames_visible},
            {"paper.frames_successful", e.paper.frames_successful},
            {"paper.success_rate", e.paper.success_rate},
            {"paper.fp_rate", e.paper.fp_rate},
            {"paper.fn_rate", e.paper.fn_rate},
            {"paper.best_point_height_error_m", e.best_point_height_error_m},
            {"strict.frames_visible", e.strict.frames_visible},
            {"strict.success_rate", e.strict.success_rate},
            {"strict.fp_border_rate", e.strict.fp_border_rate},
            {"strict.fp_ground_rate", e.strict.fp_ground_rate},
            {"strict.fp_off_target_rate", e.strict.fp_off_target_rate},
            {"strict.fn_rate", e.strict.fn_rate},
            {"stereo.pairs_used", s.pairs_used},
            {"stereo.baseline_m", s.baseline_m_mean},
            {"stereo.reprojection_error_px", s.reprojection_error_px_mean},
            {"stereo.depth_error_median_m", s.depth_error_median_m},
            {"stereo.scale_free_depth_error_median_m", s.scale_free_depth_error_median_m},
            {"stereo.depth_accuracy_m", s.expected_depth_accuracy_m}};
  for (const auto& [name, share] : NamedFnCauses(e.paper.fn_causes)) f[std::string("fn_causes.") + name] = share;
  return f;
}

// The row's JSON: every figure's mean and sd over the seeds, grouped as the names say.
Json RowJson(const Row& row, const std::vector<int>& seeds, const std::vector<Figures>& flights) {
  Json out{{"scenario", row.scenario}, {"altitude_m", row.altitude_m}, {"depth_accuracy_m", row.depth_accuracy_m},
           {"seeds", seeds}};
  std::map<std::string, std::vector<double>> values;
  for (const Figures& flight : flights) {
    for (const auto& [name, value] : flight) values[name].push_back(value);
  }
  for (const auto& [name, v] : values) {
    const std::size_t dot = name.find('.');
    const std::string group = name.substr(0, dot), key = name.substr(dot + 1);
    if (group == "fn_causes") out["paper"]["fn_causes"][key] = MeanSdJson(Summarise(v));
    else out[group][key] = MeanSdJson(Summarise(v));
  }
  out["published"] = {{"baseline_m", row.paper_baseline_m},
                      {"reprojection_error_px", row.paper_reprojection_px},
                      {"frames_visible", row.paper_visible},
                      {"frames_successful", row.paper_successful},
                      {"success_rate", static_cast<double>(row.paper_successful) / row.paper_visible},
                      {"fp_rate", Number(row.paper_fp_percent / 100)},
                      {"fn_rate", Number(row.paper_fn_percent / 100)}};
  return out;
}

// "12.3+-0.4" of a {"mean", "sd"} figure, scaled (100: per cent); "-" when it has none.
std::string Cell(const Json& figure, double scale, int decimals) {
  if (!figure.is_object() || figure["mean"].is_null()) return "-";
  char s[48];
  std::snprintf(s, sizeof s, "%.*f+-%.*f", decimals, scale * figure["mean"].get<double>(), decimals,
                figure["sd"].is_null() ? 0.0 : scale * figure["sd"].get<double>());
  return s;
}

std::string Published(const Json& v, double scale, int decimals) {
  if (v.is_null()) return "-";
  char s[32];
  std::snprintf(s, sizeof s, "%.*f", decimals, scale * v.get<double>());
  return s;
}

void PrintTable(const Json& rows, const Table2Args& args) {
  std::printf("\nTable II, method %s, %d seeds from %d (mean+-sd over the seeds; the paper's in brackets)\n",
              args.method.c_str(), args.seeds, args.first_seed);
  std::printf("%-15s | %-16s | %-12s | %-14s | %-22s | %-20s | %-13s | %s\n", "flight", "baseline m", "visible",
              "successful", "paper: success %", "FP %", "FN %", "best height err m");
  for (const Json& r : rows) {
    const Json &p = r["paper"], &pub = r["published"];
    char name[32];
    std::snprintf(name, sizeof name, "%s %.2f", r["scenario"].get<std::string>().c_str(), r["altitude_m"].get<double>());
    std::printf("%-15s | %-9s [%4.2f] | %-6s [%3d] | %-6s [%3d] | %-13s [%5.1f] | %-11s [%6s] | %-9s [%4s] | %s\n", name,
                Cell(r["stereo"]["baseline_m"], 1, 2).c_str(), pub["baseline_m"].get<double>(),
                Cell(p["frames_visible"], 1, 0).c_str(), pub["frames_visible"].get<int>(),
                Cell(p["frames_successful"], 1, 0).c_str(), pub["frames_successful"].get<int>(),
                Cell(p["success_rate"], 100, 1).c_str(), 100 * pub["success_rate"].get<double>(),
                Cell(p["fp_rate"], 100, 3).c_str(), Published(pub["fp_rate"], 100, 3).c_str(),
                Cell(p["fn_rate"], 100, 1).c_str(), Published(pub["fn_rate"], 100, 0).c_str(),
                Cell(p["best_point_height_error_m"], 1, 3).c_str());
  }
  std::printf("\n%-15s | %-8s | %-13s | %-15s | %-15s | %-15s | %-13s | %s\n", "strict", "visible", "success %",
              "FP border %", "FP ground %", "FP off target %", "FN %", "depth err m (z_acc)");
  for (const Json& r : rows) {
    const Json& s = r["strict"];
    char name[32];
    std::snprintf(name, sizeof name, "%s %.2f", r["scenario"].get<std::string>().c_str(), r["altitude_m"].get<double>());
    std::printf("%-15s | %-8s | %-13s | %-15s | %-15s | %-15s | %-13s | %s (%s)\n", name,
                Cell(s["frames_visible"], 1, 0).c_str(), Cell(s["success_rate"], 100, 1).c_str(),
                Cell(s["fp_border_rate"], 100, 3).c_str(), Cell(s["fp_ground_rate"], 100, 3).c_str(),
                Cell(s["fp_off_target_rate"], 100, 3).c_str(), Cell(s["fn_rate"], 100, 1).c_str(),
                Cell(r["stereo"]["depth_error_median_m"], 1, 3).c_str(), Cell(r["stereo"]["depth_accuracy_m"], 1, 3).c_str());
  }
}

// The row's options: the session's (its vehicle, its cut-off), the row's z_acc, the method.
Status RowOptions(const Row& row, const Session& session, const std::string& method, PipelineOptions* options) {
  *options = OptionsForSession(session);
  options->mission.depth_accuracy_m = row.depth_accuracy_m;
  std::string error;
  if (!ApplyMethod(method, options, &error)) return InvalidArgument(error);
  return Status::Ok();
}

// One flight: simulates (or reuses) it and replays it into DIR/runs/NAME, staged (all or nothing).
Status RunFlight(const Row& row, int seed, const Table2Args& args, const CancelToken& cancel, Figures* figures) {
  const std::string name = FlightName(row, seed, args.frames);
  std::string path;
  sim::Scenario scenario;
  Status s = sim::FindScenarioFile(row.scenario, sim::DefaultScenarioDirs(), &path);
  if (s.ok()) s = sim::LoadScenario(path, &scenario);
  if (!s.ok()) return s;
  const std::filesystem::path out(args.out);
  const std::string session_dir = (out / "sessions" / name).string();
  std::cout << name << ": simulating (or reusing) " << session_dir << "\n";
  if (!(s = EnsureSession(scenario, row, seed, args.frames, session_dir, cancel)).ok()) return s;
  ValidationReport validation;
  const std::optional<Session> session = LoadSession(session_dir, &validation);
  if (!session) return InvalidArgument(session_dir + ": the simulated session does not load");
  PipelineOptions options;
  if (!(s = RowOptions(row, *session, args.method, &options)).ok()) return s;
  auto folder = BeginRunFolder((out / "runs" / name).string());
  if (!folder.ok()) return folder.status();
  std::cout << name << ": replaying with z_acc " << row.depth_accuracy_m << " m, method " << args.method << "\n";
  Pipeline pipeline(options);
  struct Progress : PipelineObserver {
    TerminalProgress bar;
    void OnProgress(double fraction, std::string_view stage) override { bar.OnProgress(fraction, stage); }
  } observer;
  RunResult result;
  if (!(s = pipeline.Replay(*session, &observer, cancel, &result)).ok()) return s;
  if (!(s = CommitRunFolder(result, folder->get())).ok()) return s;
  *figures = FlightFigures(result.report);
  return Status::Ok();
}

bool Selected(const Row& row, const Table2Args& args) {
  if (args.rows.empty()) return true;
  for (const std::string& name : args.rows) {
    if (name == RowName(row)) return true;
  }
  return false;
}

int RunTable2(const Table2Args& args) {
  for (const std::string& name : args.rows) {
    bool known = false;
    std::string names;
    for (const Row& row : kRows) {
      known = known || name == RowName(row);
      names += (names.empty() ? "" : ", ") + RowName(row);
    }
    if (!known) {
      std::cerr << "perch table2: --rows: no row " << name << " (the rows: " << names << ")\n";
      return kExitUsage;
    }
  }
  PipelineOptions probe;
  std::string error;
  if (!ApplyMethod(args.method, &probe, &error)) {
    std::cerr << "perch table2: --" << error << "\n";
    return kExitUsage;
  }
  std::error_code ec;
  for (const char* sub : {"sessions", "runs"}) std::filesystem::create_directories(std::filesystem::path(args.out) / sub, ec);
  if (ec) {
    std::cerr << "perch table2: " << args.out << ": cannot create: " << ec.message() << "\n";
    return kExitFailure;
  }
  CancelToken cancel;
  const InterruptCancels interrupt(cancel);
  Json rows = Json::array();
  for (const Row& row : kRows) {
    if (!Selected(row, args)) continue;
    std::vector<int> seeds;
    std::vector<Figures> flights;
    for (int seed = args.first_seed; seed < args.first_seed + args.seeds; ++seed) {
      Figures figures;
      const Status s = RunFlight(row, seed, args, cancel, &figures);
      if (s.code() == StatusCode::kCancelled && interrupt.interrupted()) {
        std::cerr << "\nperch table2: interrupted at " << FlightName(row, seed, args.frames)
                  << "; the flights before it are complete, table2.json is not written\n";
        return kExitInterrupted;
      }
      if (!s.ok()) {
        std::cerr << "perch table2: " << FlightName(row, seed, args.frames) << ": " << s.message() << "\n";
        return kExitFailure;
      }
      seeds.push_back(seed);
      flights.push_back(std::move(figures));
    }
    rows.push_back(RowJson(row, seeds, flights));
  }
  const Json table{{"method", args.method},
                   {"seeds", {{"first", args.first_seed}, {"count", args.seeds}}},
                   {"frames", args.frames > 0 ? Json(args.frames) : Json("the scenario's")},
                   {"rows", rows}};
  const std::string file = (std::filesystem::path(args.out) / "table2.json").string();
  const Status s = WriteFileAtomically(file, table.dump(2) + "\n");
  if (!s.ok()) {
    std::cerr << "perch table2: " << s.message() << "\n";
    return kExitFailure;
  }
  PrintTable(rows, args);
  std::cout << "\nwrote " << file << "\n";
  return kExitOk;
}

}  // namespace

Command AddTable2Command(CLI::App& app) {
  auto args = std::make_shared<Table2Args>();
  CLI::App* cmd = app.add_subcommand("table2", "Regenerate the paper's Table II (landing-site detection) on simulated flights");
  cmd->add_option("--out", args->out, "Output folder: table2.json, the replays (runs/), the simulated sessions (sessions/)")->required();
  cmd->add_option("--seeds", args->seeds, "Flights per row (seeds)")->capture_default_str()->check(CLI::Range(1, 1000));
  cmd->add_option("--first-seed", args->first_seed, "The first seed (the README says which seeds the method was tuned on)")
      ->capture_default_str();
  cmd->add_option("--frames", args->frames, "Frames per flight; 0: the scenario's")->capture_default_str()->check(CLI::Range(0, 100000));
  cmd->add_option("--rows", args->rows, "Only these rows: box-1.47, box-2.19, box-3.34, building-6.51, building-10.15")
      ->delimiter(',');
  cmd->add_option("--method", args->method,
                  "default, or paper (the method's additions off), each followed by +NAME or -NAME: an addition on or "
                  "off (presmoothing, median, speckle_removal, uniqueness, hole_edges, hole_filling, rise_guard, kernel_margin)")
      ->capture_default_str();
  return {cmd, [args]() { return RunTable2(*args); }};
}

}  // namespace perch::cli
