// perch bench [--out FILE] [--frames N] [--scaling-frames N]: the whole perception's speed on
// generated data at 752x480 with StereoBM and KLT measured in the same run, as JSON
// (engine/pipeline/bench.h has the layout); to FILE (written atomically) or standard output.
// The default 10,000-frame scaling flight renders every frame on the CPU: about ten minutes on
// two cores; --scaling-frames 0 skips it.
#include <filesystem>
#include <iostream>
#include <memory>

#include <CLI/CLI.hpp>

#include "app/cli_support.h"
#include "app/commands.h"
#include "engine/core/file_util.h"
#include "engine/pipeline/bench.h"
#include "engine/sim/simulator.h"

namespace perch::cli {
namespace {

struct BenchArgs {
  std::string out;
  BenchOptions options;
};

int RunBenchCommand(const BenchArgs& args) {
  // A folder that is not there is refused before minutes of measuring.
  const std::filesystem::path parent = std::filesystem::absolute(args.out).parent_path();
  if (!args.out.empty() && !std::filesystem::is_directory(parent)) {
    std::cerr << "perch bench: --out " << args.out << ": the folder " << parent.string() << " does not exist\n";
    return kExitFailure;
  }
  TerminalProgress progress;
  BenchResult result;
  const Status s = RunBench(args.options, sim::DefaultScenarioDirs(), &progress, &result);
  if (!s.ok()) {
    std::cerr << "\nperch bench: " << s.message() << "\n";
    return kExitFailure;
  }
  const std::string json = BenchJson(result);
  if (args.out.empty()) {
    std::cout << json;
    return kExitOk;
  }
  const Status written = WriteFileAtomically(args.out, json);
  if (!written.ok()) {
    std::cerr << "perch bench: " << written.message() << "\n";
    return kExitFailure;
  }
  std::cout << "wrote " << args.out << "\n";
  return kExitOk;
}

}  // namespace

Command AddBenchCommand(CLI::App& app) {
  auto args = std::make_shared<BenchArgs>();
  CLI::App* cmd = app.add_subcommand("bench", "Time the whole perception on generated 752x480 data, with StereoBM and KLT baselines, as JSON");
  cmd->add_option("--out", args->out, "JSON file to write (default: standard output)");
  cmd->add_option("--frames", args->options.frames, "Frames of the replayed building session (>= 60)")->capture_default_str();
  cmd->add_option("--scaling-frames", args->options.scaling_frames,
                  "Frames of the endurance flight rendered on the fly (0: skip; >= 200)")
      ->capture_default_str();
  return {cmd, [args]() { return RunBenchCommand(*args); }};
}

}  // namespace perch::cli
