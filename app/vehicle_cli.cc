#include "app/vehicle_cli.h"

#include <algorithm>

#include <CLI/CLI.hpp>

#include "app/cli_support.h"
#include "engine/core/file_util.h"
#include "engine/vehicle/mission_files.h"
#include "engine/vehicle/vehicle_frame.h"

namespace perch::cli {

void AddVehicleFlags(CLI::App* cmd, VehicleArgs* a) {
  cmd->add_option("run", a->run, "A perch replay or perch fly run folder, or a trajectory file from perch plan")->required();
  cmd->add_option("--options", a->options_file, "Options JSON applied over the run's (its vehicle and export sections)");
  cmd->add_option("--frame", a->frame, "The vehicle's local frame: enu or ned (default: the run's export.frame)")
      ->check(CLI::IsMember({"enu", "ned"}));
  cmd->add_option("--offset", a->offset, "Perch's origin in the vehicle's local frame, X,Y,Z in metres in its axes");
  cmd->add_option("--origin", a->origin, "Geodetic origin LAT,LON,ALT (deg, deg, m above mean sea level); default: the session's");
  cmd->add_option("--geofence", a->geofence, "A GeoJSON file whose first Polygon the whole path must stay inside");
  cmd->add_option("--altitude", a->altitude, "Mission altitudes: relative (to home) or amsl")->check(CLI::IsMember({"relative", "amsl"}));
  cmd->add_option("--override", a->overrides, "Let a failed check through (recorded in the file): limits, site, start, ...");
  cmd->add_option("--max-speed", a->max_speed, "Horizontal speed limit, m/s (default: the run's vehicle)");
  cmd->add_option("--max-vertical-speed", a->max_vertical_speed, "Vertical speed limit, m/s");
  cmd->add_option("--max-acceleration", a->max_acceleration, "Acceleration limit, m/s^2");
  cmd->add_option("--max-jerk", a->max_jerk, "Jerk limit, m/s^3");
  cmd->add_option("--max-yaw-rate", a->max_yaw_rate, "Yaw rate limit, deg/s");
  cmd->add_option("--min-altitude", a->min_altitude, "Lowest world z of the path, m");
  cmd->add_option("--max-altitude", a->max_altitude, "Highest world z of the path, m");
}

StatusOr<ExportSource> LoadForVehicle(const VehicleArgs& a, ExportRequest* request) {
  StatusOr<ExportSource> source = LoadExportSource(a.run);
  if (!source.ok()) return source.status();
  PipelineOptions& o = source->options;
  Status s;
  if (!a.options_file.empty() && !(s = ReadPipelineOptionsFile(a.options_file, &o)).ok()) return s;
  if (!a.frame.empty()) o.export_options.frame = a.frame;
  if (!a.offset.empty()) {
    Eigen::Vector3d p;
    if (!ParsePoint(a.offset, &p)) return InvalidArgument("--offset " + a.offset + ": expected three numbers X,Y,Z in metres");
    o.export_options.local_offset_m = p;
  }
  const auto set = [](const std::optional<double>& flag, double* value) {
    if (flag) *value = *flag;
  };
  set(a.max_speed, &o.vehicle.max_horizontal_speed_mps);
  set(a.max_vertical_speed, &o.vehicle.max_vertical_speed_mps);
  set(a.max_acceleration, &o.vehicle.max_acceleration_mps2);
  set(a.max_jerk, &o.vehicle.max_jerk_mps3);
  set(a.max_yaw_rate, &o.vehicle.max_yaw_rate_dps);
  set(a.min_altitude, &o.export_options.min_altitude_m);
  set(a.max_altitude, &o.export_options.max_altitude_m);
  set(a.rate, &o.export_options.setpoint_rate_hz);
  std::string error;
  if (!o.Check(&error)) return InvalidArgument("the options with the flags applied: " + error);
  if (!a.origin.empty()) {
    GeodeticOrigin origin;
    if (!(s = ParseGeodeticOrigin(a.origin, &origin)).ok()) return s;
    request->origin = origin;
  }
  if (!a.geofence.empty()) {
    std::string text;
    if (!(s = ReadFileToString(a.geofence, &text)).ok()) return s;
    StatusOr<std::vector<Eigen::Vector2d>> fence = ReadGeoJsonPolygon(text, a.geofence);
    if (!fence.ok()) return fence.status();
    request->fence_latlon = std::move(*fence);
  }
  request->overrides = a.overrides;
  request->amsl = a.altitude == "amsl";
  return source;
}

std::string ReviewSummary(const ExportReview& review) {
  std::string out;
  for (const CheckResult& c : review.checks) {
    std::string name = "  " + c.name;
    name.resize(std::max<std::size_t>(name.size() + 1, 16), ' ');
    out += name + (c.passed ? "ok" : (c.overridden ? "OVERRIDDEN: " : "FAILED: ") + c.failure) + "\n";
  }
  return out;
}

}  // namespace perch::cli
