// The export to the vehicle, as perch export, upload and stream (and the GUI) run it: the
// feasibility checks first, then the file's text or the mission, then an atomic write. A refused
// export writes nothing; an override is written into the file.
//
//   StatusOr<ExportSource> source = LoadExportSource("out/run");
//   ExportRequest request;  request.format = "plan";
//   StatusOr<PreparedExport> out = PrepareExport(*source, request);
//   if (out.ok()) s = WriteFileAtomically("landing.plan", out->text);
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "engine/core/status.h"
#include "engine/vehicle/export_checks.h"
#include "engine/vehicle/export_source.h"
#include "engine/vehicle/mission.h"

namespace perch {

// The formats perch export writes.
const std::vector<std::string>& ExportFormats();
// Whether a format needs latitudes and longitudes (a geodetic origin).
bool FormatIsGeodetic(const std::string& format);

struct ExportRequest {
  std::string format = "csv";  // csv, yaml, plan, wpl
  std::vector<std::string> overrides;    // checks to let through, by ExportCheckNames()
  std::optional<GeodeticOrigin> origin;  // --origin: replaces the session's
  std::vector<Eigen::Vector2d> fence_latlon;  // a GeoJSON geofence polygon, (lat, lon) vertices
  bool amsl = false;  // mission altitudes above mean sea level instead of relative to home
};

// The source's own options with the request: the geodetic origin to use (the request's, else the
// session's), the check limits (with the fence in the world frame).
std::optional<GeodeticOrigin> OriginFor(const ExportSource& source, const ExportRequest& request);
StatusOr<ExportLimits> LimitsFor(const ExportSource& source, const ExportRequest& request);

struct PreparedExport {
  ExportReview review;
  std::string text;  // the file, for a file format
  std::optional<Mission> mission;  // for the geodetic formats (plan, wpl, mission) only
};

// Fails (nothing to write) when a check fails without an override, with every failure in the
// message, and when a geodetic format has no origin. `format` "mission" prepares the mission
// alone (perch upload); "stream" only the checks (perch stream).
StatusOr<PreparedExport> PrepareExport(const ExportSource& source, const ExportRequest& request);

}  // namespace perch
