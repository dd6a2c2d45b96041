// perch upload RUN --udp HOST:PORT    the landing as a mission (MAVLink mission protocol)
// perch stream RUN --udp HOST:PORT [--rate HZ]    the landing as offboard setpoints
// Both run the export's checks first (engine/vehicle/export_checks.h) and send nothing when they
// fail; both speak MAVLink 2 as a ground station (system 255, component 190) over UDP.
#include <cstdio>
#include <iostream>
#include <memory>

#include <CLI/CLI.hpp>

#include "app/cli_support.h"
#include "app/commands.h"
#include "app/vehicle_cli.h"
#include "engine/vehicle/mission_upload.h"
#include "engine/vehicle/setpoint_stream.h"

namespace perch::cli {
namespace {

struct LinkArgs {
  VehicleArgs vehicle;
  std::string udp;
  int heartbeat_timeout_ms = 5000;
  mavlink::UploadOptions upload;
};

// The checked source and what the checks prepared, or the exit code of a failure (printed).
struct Checked {
  int exit_code = kExitOk;
  std::optional<ExportSource> source;
  std::optional<PreparedExport> prepared;
};

Checked CheckForLink(const char* command, const LinkArgs& args, const std::string& format) {
  Checked out;
  ExportRequest request;
  request.format = format;
  StatusOr<ExportSource> source = LoadForVehicle(args.vehicle, &request);
  if (!source.ok()) {
    std::cerr << command << ": " << source.status().message() << "\n";
    out.exit_code = kExitFailure;
    return out;
  }
  StatusOr<PreparedExport> prepared = PrepareExport(*source, request);
  if (!prepared.ok()) {
    std::cerr << command << ": " << prepared.status().message() << "\n";
    out.exit_code = kExitFailure;
    return out;
  }
  std::printf("checks on %d samples every %.0f ms:\n%s", prepared->review.samples, prepared->review.dt_s * 1e3,
              ReviewSummary(prepared->review).c_str());
  out.source = std::move(*source);
  out.prepared = std::move(*prepared);
  return out;
}

// The checks passed and the link open, or the exit code of what failed (its message printed).
struct Connected {
  int exit_code = kExitOk;
  Checked checked;
  std::unique_ptr<mavlink::UdpTransport> link;
};

Connected Connect(const char* command, const LinkArgs& args, const std::string& format) {
  Connected out;
  out.checked = CheckForLink(command, args, format);
  if ((out.exit_code = out.checked.exit_code) != kExitOk) return out;
  StatusOr<std::unique_ptr<mavlink::UdpTransport>> link = mavlink::UdpTransport::Open(args.udp);
  if (!link.ok()) {
    std::cerr << command << ": " << link.status().message() << "\n";
    out.exit_code = kExitFailure;
    return out;
  }
  out.link = std::move(*link);
  return out;
}

int RunUpload(const LinkArgs& args) {
  Connected c = Connect("perch upload", args, "mission");
  if (c.exit_code != kExitOk) return c.exit_code;
  CancelToken cancel;
  const InterruptCancels interrupt(cancel);
  mavlink::GroundStation gcs(c.link.get());
  mavlink::UploadOptions options = args.upload;
  options.heartbeat_timeout_ms = args.heartbeat_timeout_ms;
  const Mission& mission = *c.checked.prepared->mission;
  std::printf("uploading %zu mission items to %s\n", mission.items.size(), args.udp.c_str());
  StatusOr<mavlink::UploadResult> r = mavlink::UploadMission(
      &gcs, mission, options,
      [](const mavlink::UploadProgress& p) {
        std::printf("  item %d of %d (%d resends)\n", p.sent, p.total, p.retries);
        std::fflush(stdout);
      },
      &cancel);
  if (!r.ok()) {
    std::cerr << "perch upload: " << args.udp << ": " << r.status().message() << "\n";
    return interrupt.interrupted() ? kExitInterrupted : kExitFailure;
  }
  std::printf("uploaded: %d items accepted by system %d component %d, %d requests answered, %d resends\n", r->items,
              r->vehicle.system, r->vehicle.component, r->requests, r->retries);
  return kExitOk;
}

int RunStream(const LinkArgs& args) {
  Connected c = Connect("perch stream", args, "stream");
  if (c.exit_code != kExitOk) return c.exit_code;
  CancelToken cancel;
  const InterruptCancels interrupt(cancel);
  mavlink::GroundStation gcs(c.link.get());
  const ExportSource& source = *c.checked.source;
  const double rate = source.options.export_options.setpoint_rate_hz;
  std::printf("streaming %.1f s of setpoints at %.4g Hz to %s\n", source.path.duration_s(), rate, args.udp.c_str());
  StatusOr<mavlink::StreamResult> r =
      mavlink::StreamSetpoints(&gcs, source.path, source.options.export_options, rate, args.heartbeat_timeout_ms, {}, &cancel);
  if (!r.ok()) {
    std::cerr << "perch stream: " << args.udp << ": " << r.status().message() << "\n";
    return interrupt.interrupted() ? kExitInterrupted : kExitFailure;
  }
  std::printf("streamed: %d setpoints in %.2f s (%.2f Hz) to system %d component %d\n", r->sent, r->seconds, r->rate_hz,
              r->vehicle.system, r->vehicle.component);
  return kExitOk;
}

void AddLinkFlags(CLI::App* cmd, LinkArgs* args) {
  AddVehicleFlags(cmd, &args->vehicle);
  cmd->add_option("--udp", args->udp, "The vehicle's MAVLink address, HOST:PORT (UDP)")->required();
  cmd->add_option("--heartbeat-timeout-ms", args->heartbeat_timeout_ms, "How long to wait for the vehicle's HEARTBEAT")
      ->check(CLI::Range(100, 600000));
}

}  // namespace

Command AddUploadCommand(CLI::App& app) {
  auto args = std::make_shared<LinkArgs>();
  CLI::App* cmd = app.add_subcommand("upload", "Check a run's landing trajectory and upload it as a MAVLink mission");
  AddLinkFlags(cmd, args.get());
  cmd->add_option("--protocol-timeout-ms", args->upload.protocol_timeout_ms, "Resend MISSION_COUNT after this long")
      ->check(CLI::Range(10, 60000));
  cmd->add_option("--item-timeout-ms", args->upload.item_timeout_ms, "Resend the last item after this long")
      ->check(CLI::Range(10, 60000));
  cmd->add_option("--retries", args->upload.max_retries, "Resends in a row before giving up")->check(CLI::Range(0, 100));
  return {cmd, [args]() { return RunUpload(*args); }};
}

Command AddStreamCommand(CLI::App& app) {
  auto args = std::make_shared<LinkArgs>();
  CLI::App* cmd = app.add_subcommand("stream", "Check a run's landing trajectory and stream it as offboard setpoints");
  AddLinkFlags(cmd, args.get());
  cmd->add_option("--rate", args->vehicle.rate, "Setpoints per second, at least 2 (default: export.setpoint_rate_hz, 20)");
  return {cmd, [args]() { return RunStream(*args); }};
}

}  // namespace perch::cli
