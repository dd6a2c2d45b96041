// perch table1 --seeds N --out DIR [--perception emulated|vision] [--objectives A,B] [--first-seed S] [--jobs J]
// The paper's Table I: the six objectives flown in closed loop on the rooftop scenario over N
// seeds, with the initial state, re-plan rate, landing duration, vision rate and target the
// same for every objective (the scenario's closed_loop block and the planning options), as the
// paper held them. Writes DIR/table1.json, DIR/flights.csv (one row per flight), Fig. 5's data
// DIR/fig5.csv (every J1-2-3 planning iteration's information shares) and its plot DIR/fig5.png,
// and prints the table beside the paper's numbers.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "app/cli_support.h"
#include "app/commands.h"
#include "engine/core/cancel.h"
#include "engine/core/file_util.h"
#include "engine/core/statistics.h"
#include "engine/pipeline/closed_loop.h"
#include "engine/pipeline/flight_report.h"
#include "engine/session/image_io.h"

namespace perch::cli {
namespace {

// Table I of the paper (Sect. IV), for the printout: site to target (m), path length (m), total
// jerk, per objective in ObjectiveNames() order.
constexpr double kPaperTable[3][6] = {{75.57, 28.56, 78.33, 29.15, 28.56, 28.56},
                                      {24.65, 129.42, 23.40, 259.78, 122.74, 81.58},
                                      {24.45, 142.98, 27.35, 175.66, 96.17, 68.62}};

struct Table1Args {
  int seeds = 10;
  int first_seed = 1;
  int jobs = 2;
  std::string out;
  std::string perception = "emulated";
  std::string scenario = "rooftop";
  std::vector<std::string> objectives = ObjectiveNames();
  std::string options_file;
};

struct Flight {
  std::string objective;
  int seed = 0;
  FlightOutcome outcome;
  Status status;
};

// Fig. 5: the mean share of J2 (exploitation) and J3 (exploration) per planning iteration over
// the J1-2-3 flights, drawn as two lines.
cv::Mat DrawFigure5(const std::vector<std::vector<InformationShares>>& per_flight) {
  std::size_t iterations = 0;
  for (const auto& f : per_flight) iterations = std::max(iterations, f.size());
  std::vector<double> exploit(iterations, 0), explore(iterations, 0), count(iterations, 0);
  for (const auto& f : per_flight) {
    for (std::size_t i = 0; i < f.size(); ++i) {
      exploit[i] += f[i].exploitation;
      explore[i] += f[i].exploration;
      count[i] += 1;
    }
  }
  const int w = 900, h = 520, left = 80, right = 30, top = 50, bottom = 70;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto x_of = [&](double i) { return left + static_cast<int>((w - left - right) * i / std::max<double>(1, iterations - 1)); };
  const auto y_of = [&](double v) { return top + static_cast<int>((h - top - bottom) * (1 - v)); };
  cv::rectangle(img, {left, top}, {w - right, h - bottom}, cv::Scalar(0, 0, 0), 1);
  for (int k = 0; k <= 4; ++k) {
    const double v = k / 4.0;
    cv::line(img, {left - 5, y_of(v)}, {left, y_of(v)}, cv::Scalar(0, 0, 0));
    char label[16];
    std::snprintf(label, sizeof label, "%.2f", v);
    cv::putText(img, label, {left - 60, y_of(v) + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  const std::size_t step = std::max<std::size_t>(1, iterations / 10);
  for (std::size_t i = 0; i < iterations; i += step) {
    cv::putText(img, std::to_string(i), {x_of(static_cast<double>(i)) - 8, h - bottom + 22}, cv::FONT_HERSHEY_SIMPLEX,
                0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  const auto plot = [&](const std::vector<double>& v, const cv::Scalar& colour) {
    for (std::size_t i = 1; i < iterations; ++i) {
      if (count[i - 1] == 0 || count[i] == 0) continue;
      cv::line(img, {x_of(i - 1.0), y_of(v[i - 1] / count[i - 1])}, {x_of(static_cast<double>(i)), y_of(v[i] / count[i])},
               colour, 2, cv::LINE_AA);
    }
  };
  const cv::Scalar blue(200, 90, 30), orange(30, 130, 240);
  plot(explore, orange);
  plot(exploit, blue);
  cv::putText(img, "Fig. 5: relative contribution of the information terms per planning iteration (J1-2-3, mean over seeds)",
              {left - 60, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(img, "planning iteration", {w / 2 - 70, h - 25}, cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::line(img, {w - 300, top + 20}, {w - 270, top + 20}, orange, 2, cv::LINE_AA);
  cv::putText(img, "exploration (alpha3 J3)", {w - 262, top + 25}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::line(img, {w - 300, top + 45}, {w - 270, top + 45}, blue, 2, cv::LINE_AA);
  cv::putText(img, "exploitation (alpha2 J2)", {w - 262, top + 50}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  return img;
}

int RunTable1(const Table1Args& args) {
  std::string path;
  Status s = sim::FindScenarioFile(args.scenario, sim::DefaultScenarioDirs(), &path);
  sim::Scenario scenario;
  if (s.ok()) s = sim::LoadScenario(path, &scenario);
  if (!s.ok()) {
    std::cerr << "perch table1: " << s.message() << "\n";
    return kExitFailure;
  }
  PipelineOptions base = OptionsForScenario(scenario);
  if (!args.options_file.empty() && !(s = ReadPipelineOptionsFile(args.options_file, &base)).ok()) {
    std::cerr << s.message() << "\n";
    return kExitFailure;
  }
  base.run.threads = 1;  // the flights run side by side, one core each
  std::vector<Flight> flights;
  for (const std::string& objective : args.objectives) {
    for (int seed = args.first_seed; seed < args.first_seed + args.seeds; ++seed) flights.push_back({objective, seed, {}, {}});
  }
  CancelToken cancel;
  const InterruptCancels interrupt(cancel);
  std::atomic<std::size_t> next{0}, done{0};
  std::mutex print;
  TerminalProgress progress;
  const auto worker = [&]() {
    for (std::size_t i; (i = next++) < flights.size();) {
      Flight& f = flights[i];
      PipelineOptions options = base;
      options.planning.objective = f.objective;
      FlyOptions fly;
      fly.seed = f.seed;
      fly.perception = args.perception;
      f.status = FlyClosedLoop(scenario, options, fly, nullptr, cancel, &f.outcome);
      // The table needs the flight's summary and its plans, not its perception (the field, the
      // scene model and the cloud: gigabytes over ten vision flights).
      f.outcome.perception = RunResult{};
      std::lock_guard<std::mutex> lock(print);
      progress.OnProgress(static_cast<double>(++done) / flights.size(), f.objective + " seed " + std::to_string(f.seed));
    }
  };
  std::vector<std::thread> pool;
  for (int j = 0; j < std::max(1, args.jobs); ++j) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();
  if (interrupt.interrupted()) {
    std::cerr << "\nperch table1: interrupted; nothing written\n";
    return kExitInterrupted;
  }
  for (const Flight& f : flights) {
    if (!f.status.ok()) {
      std::cerr << "perch table1: " << f.objective << " seed " << f.seed << ": " << f.status.message() << "\n";
      return kExitFailure;
    }
  }

  // The table: means and standard deviations over the seeds that landed.
  nlohmann::ordered_json table, objectives;
  std::vector<double> replan_ms;
  double worst_residual = 0;
  int accepted_plans = 0, refused_plans = 0, accepted_breaking_limits = 0;
  std::ostringstream flights_csv, fig5_csv;
  flights_csv << "objective,seed,landed,landed_safely,site_to_target_m,path_length_m,total_jerk,duration_s,plans,end\n";
  fig5_csv << "seed,iteration,t_s,to_site,j2,j3,share_j2,share_j3\n";
  std::vector<std::vector<InformationShares>> fig5;
  std::map<std::string, std::array<MeanSd, 3>> rows;
  std::map<std::string, int> safe_counts, landed_counts;
  for (const std::string& objective : args.objectives) {
    std::vector<double> target, length, jerk;
    int safe = 0, landed = 0;
    for (const Flight& f : flights) {
      if (f.objective != objective) continue;
      const FlightOutcome& o = f.outcome;
      replan_ms.insert(replan_ms.end(), o.replan_ms.begin(), o.replan_ms.end());
      for (const PlanIteration& it : o.iterations) {
        if (!it.plan.accepted) {
          ++refused_plans;
          continue;
        }
        ++accepted_plans;
        worst_residual = std::max(worst_residual, ConstraintResidual(it));
        accepted_breaking_limits += !it.plan.feasibility.ok();
      }
      char row[300];
      std::snprintf(row, sizeof row, "%s,%d,%d,%d,%.3f,%.3f,%.4f,%.2f,%zu,%s\n", objective.c_str(), f.seed, o.landed,
                    o.landed_safely, o.site_to_target_m, o.path_length_m, o.total_jerk, o.duration_s,
                    o.iterations.size(), o.end.c_str());
      flights_csv << row;
      if (o.landed) {
        ++landed;
        target.push_back(o.site_to_target_m);
        length.push_back(o.path_length_m);
        jerk.push_back(o.total_jerk);
      }
      safe += o.landed_safely;
      if (objective == "J1-2-3") {
        std::vector<InformationShares> shares;
        for (const PlanIteration& it : o.iterations) {
          const InformationShares sh = SharesOf(it.plan, base.planning);
          shares.push_back(sh);
          std::snprintf(row, sizeof row, "%d,%d,%.3f,%d,%.6g,%.6g,%.4f,%.4f\n", f.seed, it.iteration, it.t_s,
                        it.plan.to_site, it.plan.terms.j2, it.plan.terms.j3, sh.exploitation, sh.exploration);
          fig5_csv << row;
        }
        fig5.push_back(shares);
      }
    }
    rows[objective] = {Summarise(target), Summarise(length), Summarise(jerk)};
    safe_counts[objective] = safe;
    landed_counts[objective] = landed;
    objectives[objective] = {{"site_to_target_m", MeanSdJson(rows[objective][0])},
                             {"path_length_m", MeanSdJson(rows[objective][1])},
                             {"total_jerk", MeanSdJson(rows[objective][2])},
                             {"landed", landed},
                             {"landed_safely", safe}};
  }
  table["scenario"] = scenario.name;
  table["perception"] = args.perception;
  table["seeds"] = {{"first", args.first_seed}, {"count", args.seeds}};
  table["objectives"] = objectives;
  table["replan_ms"] = {{"median", Median(replan_ms)}, {"p90", Percentile(replan_ms, 0.9)}, {"count", replan_ms.size()}};
  table["constraints"] = {{"accepted_plans", accepted_plans},
                          {"refused_plans", refused_plans},
                          {"max_equality_residual", worst_residual},
                          {"accepted_plans_breaking_limits", accepted_breaking_limits}};
  table["options"] = nlohmann::ordered_json::parse(OptionsToJson(base));

  std::error_code ec;
  std::filesystem::create_directories(args.out, ec);
  const std::filesystem::path dir(args.out);
  s = WriteFileAtomically((dir / "flights.csv").string(), flights_csv.str());
  const bool with_fig5 = !fig5.empty();  // Fig. 5 is J1-2-3's
  if (s.ok() && with_fig5) s = WriteFileAtomically((dir / "fig5.csv").string(), fig5_csv.str());
  if (s.ok() && with_fig5) s = WritePng((dir / "fig5.png").string(), DrawFigure5(fig5));
  if (s.ok()) s = WriteFileAtomically((dir / "table1.json").string(), table.dump(2) + "\n");
  if (!s.ok()) {
    std::cerr << "perch table1: " << s.message() << "\n";
    return kExitFailure;
  }

  std::printf("\nTable I on %s, %d seeds from %d, %s perception (ours: mean +- sd over the landed flights; paper in brackets)\n",
              scenario.name.c_str(), args.seeds, args.first_seed, args.perception.c_str());
  std::printf("%-22s", "objective");
  for (const std::string& n : args.objectives) std::printf("%22s", n.c_str());
  const char* const names[3] = {"site to target (m)", "path length (m)", "total jerk"};
  for (int r = 0; r < 3; ++r) {
    std::printf("\n%-22s", names[r]);
    for (const std::string& n : args.objectives) {
      const MeanSd& m = rows[n][r];
      const std::size_t c = std::find(ObjectiveNames().begin(), ObjectiveNames().end(), n) - ObjectiveNames().begin();
      char cell[64];
      std::snprintf(cell, sizeof cell, "%.2f+-%.2f [%.2f]", m.mean, m.sd, kPaperTable[r][c]);
      std::printf("%22s", cell);
    }
  }
  std::printf("\n%-22s", "landed / safely");
  for (const std::string& n : args.objectives) {
    char cell[32];
    std::snprintf(cell, sizeof cell, "%d / %d of %d", landed_counts[n], safe_counts[n], args.seeds);
    std::printf("%22s", cell);
  }
  std::printf("\nre-plan: median %.1f ms, p90 %.1f ms over %zu plans (%d accepted, %d refused); equality constraints met to %.1e, "
              "%d accepted plans breaking a limit\nwrote %s/table1.json, flights.csv%s\n",
              Median(replan_ms), Percentile(replan_ms, 0.9), replan_ms.size(), accepted_plans, refused_plans,
              worst_residual, accepted_breaking_limits, args.out.c_str(), with_fig5 ? ", fig5.csv, fig5.png" : "");
  return kExitOk;
}

}  // namespace

Command AddTable1Command(CLI::App& app) {
  auto args = std::make_shared<Table1Args>();
  CLI::App* cmd = app.add_subcommand("table1", "Regenerate the paper's Table I and Fig. 5 by closed-loop flights");
  cmd->add_option("--seeds", args->seeds, "Seeds per objective")->capture_default_str()->check(CLI::Range(1, 1000));
  cmd->add_option("--first-seed", args->first_seed, "The first seed")->capture_default_str();
  cmd->add_option("--out", args->out, "Output folder (table1.json, flights.csv, fig5.csv, fig5.png)")->required();
  cmd->add_option("--perception", args->perception, "emulated (the paper's Sect. IV) or vision")
      ->check(CLI::IsMember({"vision", "emulated"}))
      ->capture_default_str();
  cmd->add_option("--scenario", args->scenario, "Scenario with a closed_loop block")->capture_default_str();
  cmd->add_option("--objectives", args->objectives, "The objectives to fly, comma-separated (default: all six)")
      ->delimiter(',')
      ->check(CLI::IsMember(ObjectiveNames()));
  cmd->add_option("--jobs", args->jobs, "Flights flown side by side")->capture_default_str()->check(CLI::Range(1, 64));
  cmd->add_option("--options", args->options_file, "Options JSON (see perch config --dump-defaults)");
  return {cmd, [args]() { return RunTable1(*args); }};
}

}  // namespace perch::cli
