#include "engine/vehicle/export_source.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "engine/core/file_util.h"
#include "engine/pipeline/run_planning.h"

namespace perch {
namespace fs = std::filesystem;
namespace {

constexpr std::size_t kMaxJsonBytes = std::size_t{64} << 20;
constexpr std::size_t kMaxFieldBytes = std::size_t{1} << 31;

Status ReadJson(const std::string& path, nlohmann::json* doc) {
  std::string text;
  Status s = ReadFileToString(path, &text, kMaxJsonBytes);
  if (!s.ok()) return s;
  try {
    *doc = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    return InvalidArgument(path + ": not valid JSON: " + e.what());
  }
  return Status::Ok();
}

// The trajectory file, parsed once; `doc` keeps it for the caller.
Status ReadTrajectory(const std::string& path, ExportSource* out, nlohmann::json* doc) {
  Status s = ReadJson(path, doc);
  if (!s.ok()) return s;
  StatusOr<FlightPath> flight = FlightPathFromJson(*doc, path);
  if (!flight.ok()) return flight.status();
  out->trajectory_file = path;
  out->path = std::move(*flight);
  if (doc->contains("objective") && (*doc)["objective"].is_string()) out->objective = (*doc)["objective"].get<std::string>();
  return Status::Ok();
}

// [x, y, z] of numbers, or false.
bool ReadPoint(const nlohmann::json& j, Eigen::Vector3d* p) {
  if (!j.is_array() || j.size() != 3) return false;
  for (int i = 0; i < 3; ++i) {
    if (!j[i].is_number()) return false;
    (*p)[i] = j[i].get<double>();
  }
  return true;
}

// The field at the surface under the path's end (the end point less the touchdown offset).
Status ReadSiteFromField(const fs::path& run, ExportSource* out) {
  const std::string path = (run / "field.bin").string();
  std::string bytes;
  Status s = ReadFileToString(path, &bytes, kMaxFieldBytes);
  if (!s.ok()) return s;
  StatusOr<ConfidenceField> field = ConfidenceField::Deserialise(bytes, path);
  if (!field.ok()) return field.status();
  Eigen::Vector3d end = out->path.SampleAt(out->path.t_end()).position.head<3>();
  end.z() -= out->options.planning.touchdown_offset_m;
  out->site = field->AtPoint(end);
  out->site_source = path;
  return Status::Ok();
}

Status ReadReplayRun(const fs::path& run, ExportSource* out) {
  Status s = ReadPipelineOptionsFile((run / "options.json").string(), &out->options);
  if (!s.ok()) return s;
  const std::string start_path = (run / "plan_start.json").string();
  std::string text;
  if (!(s = ReadFileToString(start_path, &text, kMaxJsonBytes)).ok()) return s;
  PlanStart start;
  if (!(s = PlanStartFromJson(text, start_path, &start)).ok()) return s;
  out->kind = "plan";
  out->start = start.state;
  out->start_t = start.t0;
  out->start_source = start_path + " (the session's last pose)";
  out->geodetic_origin = start.rig.geodetic_origin;
  return ReadSiteFromField(run, out);
}

Status ReadFlightRun(const fs::path& run, ExportSource* out) {
  Status s = ReadPipelineOptionsFile((run / "options.json").string(), &out->options);
  if (!s.ok()) return s;
  ValidationReport report;
  const std::string session_dir = (run / "session").string();
  const std::optional<Session> session = LoadSession(session_dir, &report);
  if (!session) return report.ToStatus();
  // The flight began at the session's frame nearest the trajectory's start.
  std::size_t index = 0;
  for (std::size_t i = 0; i < session->frames.size(); ++i) {
    if (std::abs(session->frames[i].timestamp_s - out->path.t_begin()) <
        std::abs(session->frames[index].timestamp_s - out->path.t_begin())) {
      index = i;
    }
  }
  const PlanStart start = PlanStartAtFrame(*session, index);
  out->kind = "flight";
  out->start = start.state;
  out->start_t = start.t0;
  out->start_source = session_dir + " (the flight's frame " + std::to_string(index) + ")";
  out->geodetic_origin = session->geodetic_origin;
  // perch fly keeps no field: its report's last site (the field's, at the end of the flight),
  // when the touchdown is in that site's cell box (the terminal bounds its last plan aimed at).
  nlohmann::json doc;
  const std::string report_path = (run / "report.json").string();
  if (!(s = ReadJson(report_path, &doc)).ok()) return s;
  const nlohmann::json* site = nullptr;
  if (doc.is_object() && doc.contains("perception_run") && doc["perception_run"].is_object() &&
      doc["perception_run"].contains("site") && doc["perception_run"]["site"].is_object()) {
    site = &doc["perception_run"]["site"];
  }
  Eigen::Vector3d lower, upper;
  if (!site || !site->contains("confidence") || !(*site)["confidence"].is_number() || !site->contains("terminal_bounds_m") ||
      !(*site)["terminal_bounds_m"].is_object() ||
      !ReadPoint((*site)["terminal_bounds_m"].value("lower", nlohmann::json()), &lower) ||
      !ReadPoint((*site)["terminal_bounds_m"].value("upper", nlohmann::json()), &upper)) {
    out->site_source = "perch fly keeps no field, and " + report_path + " has no site with its confidence and cell box";
    return Status::Ok();
  }
  constexpr double kRoundOffM = 0.01;
  const Eigen::Vector2d end = out->path.SampleAt(out->path.t_end()).position.head<2>();
  const Eigen::Vector2d below = (lower.head<2>() - end).cwiseMax(0.0), above = (end - upper.head<2>()).cwiseMax(0.0);
  const double off = std::max(below.maxCoeff(), above.maxCoeff());
  if (off <= kRoundOffM) {
    const double support = (*site).contains("support") && (*site)["support"].is_number() ? (*site)["support"].get<double>() : 0.0;
    out->site = FieldSample{(*site)["confidence"].get<double>(), support};
    out->site_source = report_path + " (the field's site at the end of the flight)";
  } else {
    char why[240];
    std::snprintf(why, sizeof why, "perch fly keeps no field, and the touchdown is %.2f m outside the cell of the field's "
                  "last site in %s", off, report_path.c_str());
    out->site_source = why;
  }
  return Status::Ok();
}

}  // namespace

StatusOr<ExportSource> LoadExportSource(const std::string& input) {
  ExportSource out;
  out.input = input;
  std::error_code ec;
  Status s;
  if (fs::is_directory(input, ec)) {
    const fs::path run(input);
    nlohmann::json doc;
    if (!(s = ReadTrajectory((run / "trajectory.json").string(), &out, &doc)).ok()) return s;
    if (fs::exists(run / "plan_start.json", ec)) {
      s = ReadReplayRun(run, &out);
    } else if (fs::exists(run / "session" / "session.json", ec)) {
      s = ReadFlightRun(run, &out);
    } else {
      return InvalidArgument(input + ": neither a perch replay run (no plan_start.json) nor a perch fly run (no session/)");
    }
    if (!s.ok()) return s;
    return out;
  }
  // A trajectory file written by perch plan: its run folder holds the rest.
  nlohmann::json doc;
  if (!(s = ReadTrajectory(input, &out, &doc)).ok()) return s;
  if (!doc.contains("run") || !doc["run"].is_string()) {
    return InvalidArgument(input + ": run: missing (a trajectory file names the run folder it was planned on; "
                           "write it with perch plan, or export the run folder itself)");
  }
  const fs::path run(doc["run"].get<std::string>());
  if (!fs::is_directory(run, ec)) {
    return NotFound(input + ": run: " + run.string() + " is not a folder (moved or deleted since the plan was made)");
  }
  if (!(s = ReadReplayRun(run, &out)).ok()) return s;
  return out;
}

ExportSource ExportSourceOfPlan(const PolynomialTrajectory& trajectory, const std::string& objective,
                                const PipelineOptions& options, const PlanStart& start, const ConfidenceField* field,
                                const std::string& input) {
  ExportSource out;
  out.input = input;
  out.trajectory_file = input;
  out.kind = "plan";
  out.objective = objective;
  out.path.segments = {trajectory};
  out.path.until_s = {trajectory.tf()};
  out.options = options;
  out.start = start.state;
  out.start_t = start.t0;
  out.start_source = input + " (where the plan starts)";
  out.geodetic_origin = start.rig.geodetic_origin;
  if (field) {
    Eigen::Vector3d end = trajectory.Evaluate(trajectory.tf(), 0).head<3>();
    end.z() -= options.planning.touchdown_offset_m;
    out.site = field->AtPoint(end);
    out.site_source = input + " (the run's field)";
  } else {
    out.site_source = "the run kept no field";
  }
  return out;
}

}  // namespace perch
