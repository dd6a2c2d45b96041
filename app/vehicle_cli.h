// What perch export, upload and stream share: the run to read, the flags that override its
// vehicle limits and export options, the origin, the geofence and the overrides — and reading the
// run with them applied.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "engine/core/status.h"
#include "engine/vehicle/export_source.h"
#include "engine/vehicle/exporter.h"

namespace CLI {
class App;
}

namespace perch::cli {

struct VehicleArgs {
  std::string run;
  std::string options_file;
  std::string frame;
  std::string offset;
  std::string origin;
  std::string geofence;
  std::string altitude = "relative";
  std::vector<std::string> overrides;
  std::optional<double> max_speed, max_vertical_speed, max_acceleration, max_jerk, max_yaw_rate;
  std::optional<double> min_altitude, max_altitude, rate;
};

void AddVehicleFlags(CLI::App* cmd, VehicleArgs* args);

// The run with the flags applied, and the request they make (`format` set by the caller). Errors
// name the flag or the file.
StatusOr<ExportSource> LoadForVehicle(const VehicleArgs& args, ExportRequest* request);

// One line per check, for the terminal: "  speed         ok" / "  site          OVERRIDDEN: ...".
std::string ReviewSummary(const ExportReview& review);

}  // namespace perch::cli
