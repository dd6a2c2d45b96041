// perch plan RUN --objective NAME [--weights a1,a2,a3] [--interest X,Y,Z] [--options FILE] --out FILE
// Re-plans the landing trajectory of a finished run (perch replay's folder) without running
// perception again: the run's field, exploration accumulator, scene model, options and start
// (field.bin, explore.bin, scene.bt, options.json, plan_start.json) are read back, the site is
// chosen again for the interest point, and the plan is written to FILE as trajectory.json is.
// The options: the run's, then FILE's keys, then the flags. The file names the run (`run`,
// absolute) for perch export.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "app/cli_support.h"
#include "app/commands.h"
#include "engine/core/file_util.h"
#include "engine/pipeline/run_planning.h"
#include "engine/planning/plan_json.h"

namespace perch::cli {
namespace {

struct PlanArgs {
  std::string run;
  std::string objective;
  std::string weights;
  std::string interest;
  std::string options_file;
  std::string out;
};

int RunPlanCommand(const PlanArgs& args) {
  StatusOr<RunForPlanning> run = ReadRunForPlanning(args.run);
  if (!run.ok()) {
    std::cerr << "perch plan: " << run.status().message() << "\n";
    return kExitFailure;
  }
  PipelineOptions options = run->options;
  if (!args.options_file.empty()) {
    const Status s = ReadPipelineOptionsFile(args.options_file, &options);
    if (!s.ok()) {
      std::cerr << s.message() << "\n";
      return kExitFailure;
    }
  }
  if (!args.objective.empty() && !ApplyObjective("perch plan", args.objective, &options.planning)) return kExitUsage;
  if (!args.weights.empty() && !ApplyWeights("perch plan", args.weights, &options.planning)) return kExitUsage;
  if (!args.interest.empty()) {
    Eigen::Vector3d p;
    if (!ParsePoint(args.interest, &p)) {
      std::cerr << "perch plan: --interest " << args.interest << ": expected three numbers X,Y,Z in metres\n";
      return kExitUsage;
    }
    options.mission.interest_point_m = p;
  }
  // J3's accumulator was built at the run's sigma_explore from its first frame on: another one
  // needs the run again, not a re-plan (the GUI replays for it too).
  if (std::abs(options.planning.sigma_explore_m - run->explore->kernel_sigma_m()) > 1e-9) {
    std::fprintf(stderr,
                 "perch plan: planning.sigma_explore_m %.4g m: the run's exploration accumulator (%s/explore.bin) was "
                 "built at %.4g m; replay the session with the new value (perch replay --options FILE)\n",
                 options.planning.sigma_explore_m, args.run.c_str(), run->explore->kernel_sigma_m());
    return kExitFailure;
  }
  const HeightGrid heights = run->scene->MakeHeightGrid(options.mission.ground_level_m);
  StatusOr<RunPlan> plan = PlanOnRun(*run->field, run->explore.get(), heights, run->start, options);
  if (!plan.ok()) {
    std::cerr << "perch plan: " << args.run << ": " << plan.status().message() << "\n";
    return kExitFailure;
  }
  // The run the plan was made on, absolute, so that perch export finds its start, field and origin.
  nlohmann::ordered_json doc = PlanJson(plan->plan, options.planning, options.vehicle);
  std::error_code ec;
  doc["run"] = std::filesystem::absolute(args.run, ec).lexically_normal().string();
  const Status s = WriteFileAtomically(args.out, doc.dump(2) + "\n");
  if (!s.ok()) {
    std::cerr << "perch plan: " << s.message() << "\n";
    return kExitFailure;
  }
  const Plan& p = plan->plan;
  std::printf("%s plan %s: %.1f s, J1 %.4g, J2 %.3g, J3 %.3g, %d evaluations in %.1f ms%s%s\nwrote %s\n",
              p.objective.c_str(), p.accepted ? "accepted" : "REFUSED", p.trajectory.duration_s(), p.terms.j1,
              p.terms.j2, p.terms.j3, p.evaluations, p.optimise_ms, p.accepted ? "" : ": ",
              p.accepted ? "" : p.refusal.c_str(), args.out.c_str());
  return p.accepted ? kExitOk : kExitFailure;
}

}  // namespace

Command AddPlanCommand(CLI::App& app) {
  auto args = std::make_shared<PlanArgs>();
  CLI::App* cmd = app.add_subcommand("plan", "Re-plan a finished run's landing trajectory without running perception again");
  cmd->add_option("run", args->run, "A perch replay output folder")->required();
  cmd->add_option("--objective", args->objective, "J1, J1+4, J1-2, J1+5, J1-3 or J1-2-3 (default: the run's)");
  cmd->add_option("--weights", args->weights, "alpha1,alpha2,alpha3 (default: the run's)");
  cmd->add_option("--interest", args->interest, "The point the vehicle must watch, X,Y,Z in metres (default: the run's)");
  cmd->add_option("--options", args->options_file, "Options JSON applied over the run's options");
  cmd->add_option("--out", args->out, "The trajectory file to write (trajectory.json format)")->required();
  return {cmd, [args]() { return RunPlanCommand(*args); }};
}

}  // namespace perch::cli
