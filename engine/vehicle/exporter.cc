#include "engine/vehicle/exporter.h"

#include <algorithm>

#include "engine/core/version.h"
#include "engine/vehicle/mission_files.h"
#include "engine/vehicle/setpoint_files.h"
#include "engine/vehicle/vehicle_frame.h"

namespace perch {

const std::vector<std::string>& ExportFormats() {
  static const std::vector<std::string> formats = {"csv", "yaml", "plan", "wpl"};
  return formats;
}

bool FormatIsGeodetic(const std::string& format) {
  return format == "plan" || format == "wpl" || format == "mission";
}

std::optional<GeodeticOrigin> OriginFor(const ExportSource& source, const ExportRequest& request) {
  return request.origin ? request.origin : source.geodetic_origin;
}

StatusOr<ExportLimits> LimitsFor(const ExportSource& source, const ExportRequest& request) {
  ExportLimits limits = ExportLimitsFor(source.options);
  if (!request.fence_latlon.empty()) {
    const std::optional<GeodeticOrigin> origin = OriginFor(source, request);
    if (!origin) {
      return InvalidArgument(source.input + ": a geofence polygon needs a geodetic origin, and the session has none: "
                             "give one with --origin LAT,LON,ALT");
    }
    const GeodeticFrame geo(*origin);
    for (const Eigen::Vector2d& v : request.fence_latlon) limits.fence_polygon.push_back(geo.ToLocal(v.x(), v.y(), 0).head<2>());
  }
  return limits;
}

namespace {

std::string Joined(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

}  // namespace

StatusOr<PreparedExport> PrepareExport(const ExportSource& source, const ExportRequest& request) {
  const bool known = request.format == "mission" || request.format == "stream" ||
                     std::count(ExportFormats().begin(), ExportFormats().end(), request.format) > 0;
  if (!known) return InvalidArgument("format " + request.format + ": expected one of " + Joined(ExportFormats()));
  for (const std::string& name : request.overrides) {
    if (std::count(ExportCheckNames().begin(), ExportCheckNames().end(), name) == 0) {
      return InvalidArgument("--override " + name + ": no such check (the checks: " + Joined(ExportCheckNames()) + ")");
    }
  }
  const std::optional<GeodeticOrigin> origin = OriginFor(source, request);
  if (FormatIsGeodetic(request.format) && !origin) {
    return InvalidArgument(source.input + ": " + request.format + " needs latitudes and longitudes, and the session has no "
                           "geodetic_origin: give one with --origin LAT,LON,ALT");
  }
  StatusOr<ExportLimits> limits = LimitsFor(source, request);
  if (!limits.ok()) return limits.status();
  PreparedExport out;
  out.review = ReviewExport(source, *limits, request.overrides);
  if (!out.review.ok()) {
    return FailedPrecondition(source.input + ": refused, nothing written:\n" + out.review.Reason() +
                              "(--override CHECK lets a check through and records it in the file)");
  }
  // A WPL file has no place for a note: an override could not be recorded in it, so none is let
  // through into one.
  if (request.format == "wpl" && !out.review.overrides().empty()) {
    return FailedPrecondition(source.input + ": refused, nothing written: QGC WPL 110 has no room to record the "
                              "overridden checks (" + Joined(out.review.overrides()) + "); export a .plan, which "
                              "records them");
  }
  const VehicleFrame frame(source.options.export_options);
  ExportProvenance provenance;
  provenance.generator = std::string("Perch ") + kVersion;
  provenance.source = source.trajectory_file;
  provenance.objective = source.objective;
  provenance.frame = frame.Describe();
  provenance.t0_s = source.path.t_begin();
  provenance.overrides = out.review.overrides();
  // The mission only for the formats that carry one (the origin is there: checked above).
  std::optional<GeodeticFrame> geo;
  if (FormatIsGeodetic(request.format)) {
    geo.emplace(*origin);
    out.mission = MissionFromPath(source.path, *geo, source.options.export_options, request.amsl);
  }
  if (request.format == "csv") {
    out.text = SetpointCsv(source.path, frame, source.options.export_options.setpoint_rate_hz, provenance);
  } else if (request.format == "yaml") {
    out.text = PolynomialYaml(source.path, frame, provenance);
  } else if (request.format == "plan") {
    std::vector<std::vector<Eigen::Vector2d>> fences;
    if (!request.fence_latlon.empty()) fences.push_back(request.fence_latlon);
    const ExportOptions& e = source.options.export_options;
    if (e.geofence_min_m && e.geofence_max_m) {  // the options' box, its corners counter-clockwise
      std::vector<Eigen::Vector2d> box;
      for (const auto& [x, y] : {std::pair{e.geofence_min_m->x(), e.geofence_min_m->y()},
                                 {e.geofence_max_m->x(), e.geofence_min_m->y()},
                                 {e.geofence_max_m->x(), e.geofence_max_m->y()},
                                 {e.geofence_min_m->x(), e.geofence_max_m->y()}}) {
        const Geodetic g = geo->ToGeodetic(Eigen::Vector3d(x, y, 0));
        box.emplace_back(g.latitude_deg, g.longitude_deg);
      }
      fences.push_back(box);
    }
    out.text = QgcPlanJson(*out.mission, fences, provenance);
  } else if (request.format == "wpl") {
    out.text = QgcWpl(*out.mission);
  }
  return out;
}

}  // namespace perch
