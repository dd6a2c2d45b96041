// perch fly SCENARIO --objective NAME --seed N --out DIR [--perception vision|emulated]
//            [--weights a1,a2,a3] [--options FILE]
// A closed-loop landing on a scenario (FlyClosedLoop): the vehicle flies the current plan from
// the scenario's initial state, perception updates the field at the vision rate, the planner
// re-plans, until it has landed or the time limit. DIR gets the flown frames as a session
// (DIR/session: perch replay and perch-gui open it), trajectory.json, plans.csv, options.json and
// report.json last; it is written as a whole (staged, then renamed into place).
#include <cstdio>
#include <iostream>
#include <memory>

#include <CLI/CLI.hpp>

#include "app/cli_support.h"
#include "app/commands.h"
#include "engine/core/cancel.h"
#include "engine/pipeline/closed_loop.h"
#include "engine/pipeline/flight_report.h"
#include "engine/pipeline/run_result.h"

namespace perch::cli {
namespace {

struct FlyArgs {
  std::string scenario;
  std::string objective = "J1-2-3";
  std::string out;
  std::string weights;
  std::string options_file;
  FlyOptions fly;
};

int RunFly(const FlyArgs& args) {
  std::string path;
  Status s = sim::FindScenarioFile(args.scenario, sim::DefaultScenarioDirs(), &path);
  sim::Scenario scenario;
  if (s.ok()) s = sim::LoadScenario(path, &scenario);
  if (!s.ok()) {
    std::cerr << "perch fly: " << s.message() << "\n";
    return kExitFailure;
  }
  PipelineOptions options = OptionsForScenario(scenario);
  if (!args.options_file.empty()) {
    s = ReadPipelineOptionsFile(args.options_file, &options);
    if (!s.ok()) {
      std::cerr << s.message() << "\n";
      return kExitFailure;
    }
  }
  if (!ApplyObjective("perch fly", args.objective, &options.planning)) return kExitUsage;
  if (!args.weights.empty() && !ApplyWeights("perch fly", args.weights, &options.planning)) return kExitUsage;
  auto out = BeginRunFolder(args.out);
  if (!out.ok()) {
    std::cerr << "perch fly: " << out.status().message() << "\n";
    return kExitFailure;
  }
  FlyOptions fly = args.fly;
  fly.session_folder = (*out)->Path("session");
  TerminalProgress progress;
  CancelToken cancel;
  const InterruptCancels interrupt(cancel);
  FlightOutcome outcome;
  s = FlyClosedLoop(scenario, options, fly, &progress, cancel, &outcome);
  if (s.code() == StatusCode::kCancelled && interrupt.interrupted()) {
    std::cerr << "\nperch fly: interrupted (" << s.message() << "); " << args.out << " left as it was\n";
    return kExitInterrupted;
  }
  if (s.ok()) s = WriteFlightOutputs(outcome, options, args.fly, scenario.name, (*out)->staging());
  if (s.ok()) s = (*out)->Commit();
  if (!s.ok()) {
    std::cerr << "perch fly: " << s.message() << "\n";
    return kExitFailure;
  }
  std::printf("%s on %s, seed %d (%s): %s after %.1f s, %zu plans; ", outcome.objective.c_str(), scenario.name.c_str(),
              args.fly.seed, args.fly.perception.c_str(), outcome.end.c_str(), outcome.duration_s,
              outcome.iterations.size());
  if (outcome.landed) {
    std::printf("landed %s at (%.2f, %.2f, %.2f), %.2f m from the target\n", outcome.landed_safely ? "safely" : "UNSAFELY",
                outcome.touchdown_m.x(), outcome.touchdown_m.y(), outcome.touchdown_m.z(), outcome.site_to_target_m);
  } else {
    std::printf("not landed\n");
  }
  std::printf("path %.1f m, total jerk %.3g; report: %s/report.json, session: %s/session\n", outcome.path_length_m,
              outcome.total_jerk, args.out.c_str(), args.out.c_str());
  return kExitOk;
}

}  // namespace

Command AddFlyCommand(CLI::App& app) {
  auto args = std::make_shared<FlyArgs>();
  CLI::App* cmd = app.add_subcommand("fly", "Fly a closed-loop landing on a scenario: perception and planning together");
  cmd->add_option("scenario", args->scenario, "Scenario name or file (it needs a closed_loop block: rooftop)")->required();
  cmd->add_option("--objective", args->objective, "J1, J1+4, J1-2, J1+5, J1-3 or J1-2-3 (Table I)")->capture_default_str();
  cmd->add_option("--seed", args->fly.seed, "Seeds the tracking error, the estimator and the perception's noise")->capture_default_str();
  cmd->add_option("--out", args->out, "Output folder (session, trajectory.json, plans.csv, report.json)")->required();
  cmd->add_option("--perception", args->fly.perception,
                  "vision: the whole perception pipeline on rendered frames; emulated: confidences from the scene (Sect. IV)")
      ->check(CLI::IsMember({"vision", "emulated"}))
      ->capture_default_str();
  cmd->add_option("--weights", args->weights, "alpha1,alpha2,alpha3 (default: the options')");
  cmd->add_option("--options", args->options_file, "Options JSON (see perch config --dump-defaults)");
  return {cmd, [args]() { return RunFly(*args); }};
}

}  // namespace perch::cli
