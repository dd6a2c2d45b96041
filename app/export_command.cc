// perch export RUN --format csv|yaml|plan|wpl --out FILE [--frame ned] [--origin LAT,LON,ALT] ...
// Checks the run's landing trajectory against the vehicle's limits, the altitude bounds, the
// geofence, the site's confidence and the vehicle's state (engine/vehicle/export_checks.h), then
// writes it in one of the vehicle's formats, atomically. A refused export exits 1 and writes
// nothing; --override CHECK lets one check through and records it in the file.
#include <cstdio>
#include <iostream>
#include <memory>

#include <CLI/CLI.hpp>

#include "app/commands.h"
#include "app/vehicle_cli.h"
#include "engine/core/file_util.h"

namespace perch::cli {
namespace {

struct ExportArgs {
  VehicleArgs vehicle;
  std::string format;
  std::string out;
};

int RunExportCommand(const ExportArgs& args) {
  ExportRequest request;
  request.format = args.format;
  StatusOr<ExportSource> source = LoadForVehicle(args.vehicle, &request);
  if (!source.ok()) {
    std::cerr << "perch export: " << source.status().message() << "\n";
    return kExitFailure;
  }
  StatusOr<PreparedExport> prepared = PrepareExport(*source, request);
  if (!prepared.ok()) {
    std::cerr << "perch export: " << prepared.status().message() << "\n";
    return kExitFailure;
  }
  const Status s = WriteFileAtomically(args.out, prepared->text);
  if (!s.ok()) {
    std::cerr << "perch export: " << s.message() << "\n";
    return kExitFailure;
  }
  std::printf("checks on %d samples every %.0f ms:\n%s", prepared->review.samples, prepared->review.dt_s * 1e3,
              ReviewSummary(prepared->review).c_str());
  std::printf("wrote %s (%s, %.1f s", args.out.c_str(), args.format.c_str(), source->path.duration_s());
  if (prepared->mission) {
    std::printf(", %zu mission items", prepared->mission->items.size());
  }
  std::printf(")\n");
  return kExitOk;
}

}  // namespace

Command AddExportCommand(CLI::App& app) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* cmd = app.add_subcommand("export", "Check a run's landing trajectory and write it for the vehicle");
  AddVehicleFlags(cmd, &args->vehicle);
  cmd->add_option("--format", args->format, "csv (setpoints), yaml (polynomial segments), plan (QGroundControl), wpl (QGC WPL 110)")
      ->required()
      ->check(CLI::IsMember(ExportFormats()));
  cmd->add_option("--out", args->out, "The file to write (replaced atomically)")->required();
  cmd->add_option("--rate", args->vehicle.rate, "CSV setpoints per second (default: the run's export.setpoint_rate_hz)");
  return {cmd, [args]() { return RunExportCommand(*args); }};
}

}  // namespace perch::cli
