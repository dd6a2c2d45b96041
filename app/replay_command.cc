// perch replay SESSION --out DIR [--options FILE]: perception over every frame of a session,
// with a progress bar; writes DIR/report.json, DIR/options.json and DIR/cloud.ply.
#include <iostream>
#include <memory>

#include <CLI/CLI.hpp>

#include "app/cli_support.h"
#include "app/commands.h"
#include "engine/core/cancel.h"
#include "engine/pipeline/pipeline.h"

namespace perch::cli {
namespace {

struct ReplayArgs {
  std::string session;
  std::string out;
  std::string options_file;
};

int RunReplay(const ReplayArgs& args) {
  PipelineOptions options;
  if (!args.options_file.empty()) {
    const Status s = ReadOptionsFile(args.options_file, &options);
    if (!s.ok()) {
      std::cerr << s.message() << "\n";
      return kExitFailure;
    }
  }
  // Every pipeline entry point refuses an invalid session with the validator's messages.
  ValidationReport validation;
  const std::optional<Session> session = LoadSession(args.session, &validation);
  for (const Problem& p : validation.problems) std::cerr << p.ToString() << "\n";
  if (!session) {
    std::cerr << "perch replay: " << args.session << ": not a valid session\n";
    return kExitFailure;
  }
  Pipeline pipeline(options);
  ReplayReport report;
  struct TerminalObserver : PipelineObserver {
    TerminalProgress bar;
    void OnProgress(double fraction, std::string_view stage) override { bar.OnProgress(fraction, stage); }
  } observer;
  Status s = pipeline.Replay(*session, &observer, CancelToken(), &report);
  if (s.ok()) s = WriteReplayOutputs(report, options, pipeline, args.out);
  if (!s.ok()) {
    std::cerr << "perch replay: " << s.message() << "\n";
    return kExitFailure;
  }
  std::cout << "report: " << args.out << "/report.json (" << report.stereo.pairs_used << " stereo pairs of "
            << report.stereo.frames << " frames, " << report.cloud_points << " cloud points)\n";
  return kExitOk;
}

}  // namespace

Command AddReplayCommand(CLI::App& app) {
  auto args = std::make_shared<ReplayArgs>();
  CLI::App* cmd = app.add_subcommand("replay", "Run perception over a session and write a report");
  cmd->add_option("session", args->session, "Session folder")->required();
  cmd->add_option("--out", args->out, "Output folder (report.json, options.json, cloud.ply)")->required();
  cmd->add_option("--options", args->options_file, "Options JSON (see perch config --dump-defaults)");
  return {cmd, [args]() { return RunReplay(*args); }};
}

}  // namespace perch::cli
