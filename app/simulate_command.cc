// perch simulate SCENARIO --out SESSION [--seed N] [--altitude M] [--frames N] [...]
#include <iostream>
#include <memory>

#include <CLI/CLI.hpp>

#include "app/cli_support.h"
#include "app/commands.h"
#include "engine/core/cancel.h"
#include "engine/sim/simulator.h"

namespace perch::cli {
namespace {

struct SimulateArgs {
  std::string scenario;
  std::string out;
  bool force = false;
  sim::SimulateOptions options;
};

int RunSimulate(const SimulateArgs& args) {
  std::string path;
  Status s = sim::FindScenarioFile(args.scenario, sim::DefaultScenarioDirs(), &path);
  if (!s.ok()) {
    std::cerr << "perch simulate: " << s.message() << "\n";
    return kExitFailure;
  }
  sim::Scenario scenario;
  s = sim::LoadScenario(path, &scenario);
  if (!s.ok()) {
    std::cerr << s.message() << "\n";
    return kExitFailure;
  }
  TerminalProgress progress;
  CancelToken cancel;
  const InterruptCancels interrupt(cancel);
  s = sim::SimulateSession(scenario, args.options, args.out, args.force, &progress, cancel);
  if (s.code() == StatusCode::kCancelled && interrupt.interrupted()) {
    std::cerr << "\nperch simulate: interrupted; " << args.out << " not written\n";
    return kExitInterrupted;
  }
  if (!s.ok()) {
    std::cerr << "perch simulate: " << s.message() << "\n";
    return kExitFailure;
  }
  std::cout << "wrote " << args.out << "\n";
  return kExitOk;
}

}  // namespace

Command AddSimulateCommand(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "simulate", "Render a synthetic flight with exact ground truth (box, building, rooftop)");
  cmd->add_option("scenario", args->scenario, "Scenario name or scenario file")->required();
  cmd->add_option("--out", args->out, "Session folder to write (must not exist)")->required();
  cmd->add_flag("--force", args->force, "Replace the session folder if it exists");
  sim::SimulateOptions& o = args->options;
  cmd->add_option("--seed", o.seed, "Random seed: pose errors and sensor noise")->capture_default_str();
  cmd->add_option("--altitude", o.altitude_m, "Camera height above the ground in m (default: the scenario's)");
  cmd->add_option("--frames", o.frames, "Number of frames (default: the scenario's)");
  cmd->add_option("--position-noise", o.position_noise_m, "Estimator position error, m (1 sigma)")->capture_default_str();
  cmd->add_option("--rotation-noise", o.rotation_noise_deg, "Estimator attitude error, deg (1 sigma)")->capture_default_str();
  cmd->add_option("--sensor-noise", o.sensor_noise_dn, "Sensor noise, grey levels (1 sigma)")->capture_default_str();
  cmd->add_option("--vignetting", o.vignetting, "Darkening at the image corners, 0..0.9")->capture_default_str();
  cmd->add_option("--distortion", o.distortion,
                  "Lens: pinhole, radtan:k1,k2,p1,p2[,k3], equidistant:k1,k2,k3,k4, cahvore:r0,r1,r2,e0,e1,e2,L")
      ->capture_default_str();
  cmd->add_flag("--saturated-patches", o.saturated_patches, "Add over-exposed patches (the paper's Fig. 8d)");
  cmd->add_flag("!--no-antialias", o.antialias, "Sample each pixel once (faster, aliased edges)");
  return {cmd, [args]() {
            std::string error;
            if (!args->options.Check(&error)) {
              std::cerr << "perch simulate: " << error << "\n";
              return kExitUsage;
            }
            return RunSimulate(*args);
          }};
}

}  // namespace perch::cli
