#include "engine/pipeline/run_planning.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "engine/core/file_util.h"
#include "engine/core/json_number.h"
#include "engine/planning/sensor_model.h"

namespace perch {
namespace {

// The terminal box's height above the site's surface plus the touchdown offset, m (as the closed
// loop's).
constexpr double kTouchdownBoxM = 0.02;
constexpr double kInterestBoxM = 0.5;
constexpr std::size_t kMaxRunFileBytes = std::size_t{1} << 31;

FlatVector BodyAt(const Frame& frame, const Pose& camera_from_body) {
  const Pose world_from_body = frame.world_from_camera * camera_from_body;
  const Eigen::Vector3d forward = world_from_body.rotation * Eigen::Vector3d::UnitX();
  FlatVector v;
  v << world_from_body.translation, std::atan2(forward.y(), forward.x());
  return v;
}

}  // namespace

PlanStart PlanStartAtFrame(const Session& session, std::size_t index) {
  PlanStart start;
  start.rig.name = session.name;
  start.rig.camera = session.camera;
  start.rig.camera_from_body = session.camera_from_body;
  start.rig.intrinsics_calibrated = session.intrinsics_calibrated;
  start.rig.geodetic_origin = session.geodetic_origin;
  const std::size_t n = session.frames.size();
  if (n == 0) return start;
  index = std::min(index, n - 1);
  start.state.value = BodyAt(session.frames[index], session.camera_from_body);
  start.t0 = session.frames[index].timestamp_s;
  if (n >= 2) {
    // The velocity over the frame interval ending at `index` (the first frame: the one after it).
    const std::size_t a = index == 0 ? 0 : index - 1, b = index == 0 ? 1 : index;
    const FlatVector from = BodyAt(session.frames[a], session.camera_from_body);
    const FlatVector to = BodyAt(session.frames[b], session.camera_from_body);
    const double dt = session.frames[b].timestamp_s - session.frames[a].timestamp_s;
    if (dt > 0) {
      start.state.rate = (to - from) / dt;
      start.state.rate[kAxisYaw] = std::remainder(to[kAxisYaw] - from[kAxisYaw], 2 * M_PI) / dt;
    }
  }
  return start;
}

PlanStart PlanStartFromSession(const Session& session) {
  return PlanStartAtFrame(session, session.frames.empty() ? 0 : session.frames.size() - 1);
}

std::string PlanStartToJson(const PlanStart& start) {
  ReportJson j;
  j["t0_s"] = start.t0;
  const FlatVector& v = start.state.value;
  const FlatVector& r = start.state.rate;
  j["position_m"] = {v.x(), v.y(), v.z()};
  j["yaw_rad"] = v[kAxisYaw];
  j["velocity_mps"] = {r.x(), r.y(), r.z()};
  j["yaw_rate_radps"] = r[kAxisYaw];
  j["rig"] = ReportJson::parse(SensorRigToJson(start.rig));
  return j.dump(2) + "\n";
}

Status PlanStartFromJson(const std::string& text, const std::string& source, PlanStart* start) {
  ReportJson j;
  try {
    j = ReportJson::parse(text);
  } catch (const ReportJson::exception& e) {
    return InvalidArgument(source + ": not valid JSON: " + e.what());
  }
  PlanStart out;
  try {
    out.t0 = j.at("t0_s").get<double>();
    const auto p = j.at("position_m").get<std::vector<double>>();
    const auto v = j.at("velocity_mps").get<std::vector<double>>();
    if (p.size() != 3 || v.size() != 3) return InvalidArgument(source + ": position_m and velocity_mps take 3 numbers");
    out.state.value << p[0], p[1], p[2], j.at("yaw_rad").get<double>();
    out.state.rate << v[0], v[1], v[2], j.at("yaw_rate_radps").get<double>();
  } catch (const ReportJson::exception& e) {
    return InvalidArgument(source + ": " + e.what());
  }
  if (!out.state.value.allFinite() || !out.state.rate.allFinite()) return InvalidArgument(source + ": a start value is not finite");
  if (!j.contains("rig")) return InvalidArgument(source + ": rig: missing");
  const Status s = SensorRigFromJson(j["rig"].dump(), source + ": rig", &out.rig);
  if (!s.ok()) return s;
  *start = std::move(out);
  return Status::Ok();
}

std::vector<LandingCandidate> PlanningCandidates(const ConfidenceField& field, const HeightGrid& heights,
                                                 const PipelineOptions& options) {
  // The plan may end anywhere in the cell's box (its terminal bounds): the whole box, not only its
  // centre, must be clear by the vehicle's radius — half the cell's diagonal more.
  const double clear_m = options.vehicle.radius_m + 0.5 * std::sqrt(2.0) * field.cell_m();
  return ConfirmedBySurface(FindCandidates(field.TopSurface(options.field.site_min_support), options.field), heights,
                            clear_m, 2 * options.scene.resolution_m);
}

std::optional<LandingSite> PlanningSite(const ConfidenceField& field, const HeightGrid& heights,
                                        const PipelineOptions& options) {
  return SelectSite(PlanningCandidates(field, heights, options), options.mission.interest_point_m, field.cell_m());
}

void AimRequest(const std::optional<LandingSite>& site, const ConfidenceField* field, const Eigen::Vector3d& interest,
                const HeightGrid& heights, const PlanningOptions& planning, double lowest_search_z, PlanRequest* request) {
  if (site && field) {
    request->to_site = true;
    request->floor_z_m = -std::numeric_limits<double>::infinity();
    const Eigen::Vector3d lift(0, 0, planning.touchdown_offset_m);
    request->goal_lower = site->lower_m + lift;
    request->goal_upper = site->upper_m + lift + Eigen::Vector3d(0, 0, kTouchdownBoxM);
    request->site = InformationTarget{site->cell.position_m, field->kernel_sigma_m(), site->cell.support};
    return;
  }
  request->to_site = false;
  request->site.reset();
  // The safe altitude holds along the whole search, not only at its goal: the vehicle stays clear
  // of everything mapped so far (and of the roof it may not have seen yet) until there is a site.
  request->floor_z_m = std::max(heights.max_z() + planning.safe_altitude_m, lowest_search_z - planning.touchdown_offset_m);
  Eigen::Vector3d above(interest.x(), interest.y(), request->floor_z_m + planning.touchdown_offset_m);
  const Eigen::Vector2d from_interest = request->start.value.head<2>() - interest.head<2>();
  if (planning.search_orbit_m > 0 && from_interest.norm() < 2 * planning.search_orbit_m) {
    const double bearing = std::atan2(from_interest.y(), from_interest.x()) + M_PI / 2;
    above.head<2>() += planning.search_orbit_m * Eigen::Vector2d(std::cos(bearing), std::sin(bearing));
  }
  request->goal_lower = above - Eigen::Vector3d(kInterestBoxM, kInterestBoxM, 0);
  request->goal_upper = above + Eigen::Vector3d(kInterestBoxM, kInterestBoxM, kTouchdownBoxM);
}

StatusOr<RunPlan> PlanOnRun(const ConfidenceField& field, const ConfidenceField* explore, const HeightGrid& heights,
                            const PlanStart& start, const PipelineOptions& options,
                            const std::vector<LandingCandidate>* candidates) {
  const std::optional<Eigen::Vector3d>& interest = options.mission.interest_point_m;
  RunPlan out;
  out.site = candidates ? SelectSite(*candidates, interest, field.cell_m()) : PlanningSite(field, heights, options);
  if (!out.site && !interest) return FailedPrecondition("no landing site and no interest point to plan towards");
  PlanRequest request;
  request.start = start.state;
  request.t0 = start.t0;
  request.heights = &heights;
  if (interest && explore) {
    request.interest = InformationTarget{*interest, explore->kernel_sigma_m(), explore->AtPoint(*interest).support};
  }
  // Without a site there is an interest point (checked above) to search towards.
  AimRequest(out.site, &field, interest.value_or(Eigen::Vector3d::Zero()), heights, options.planning,
             start.state.value.z(), &request);
  const SensorModel sensor(start.rig.camera, start.rig.camera_from_body, options.field.sample_stride_px,
                           options.planning.min_stereo_altitude_m);
  out.plan = Planner(options.planning, options.vehicle, sensor).MakePlan(request, nullptr);
  out.goal_lower_m = request.goal_lower;
  out.goal_upper_m = request.goal_upper;
  return out;
}

StatusOr<RunForPlanning> ReadRunForPlanning(const std::string& run_folder) {
  const std::filesystem::path dir(run_folder);
  RunForPlanning run;
  const std::string options_path = (dir / "options.json").string();
  Status s = ReadPipelineOptionsFile(options_path, &run.options);
  if (!s.ok()) return s;
  const auto read_field = [&](const char* name, std::shared_ptr<const ConfidenceField>* out) -> Status {
    const std::string path = (dir / name).string();
    std::string bytes;
    Status read = ReadFileToString(path, &bytes, kMaxRunFileBytes);
    if (!read.ok()) return read;
    StatusOr<ConfidenceField> field = ConfidenceField::Deserialise(bytes, path);
    if (!field.ok()) return field.status();
    *out = std::make_shared<const ConfidenceField>(std::move(*field));
    return Status::Ok();
  };
  if (!(s = read_field("field.bin", &run.field)).ok()) return s;
  if (!(s = read_field("explore.bin", &run.explore)).ok()) return s;
  StatusOr<SceneModel> scene = SceneModel::ReadOctoMap((dir / "scene.bt").string(), run.options.scene);
  if (!scene.ok()) return scene.status();
  run.scene = std::make_shared<const SceneModel>(std::move(*scene));
  const std::string start_path = (dir / "plan_start.json").string();
  std::string text;
  if (!(s = ReadFileToString(start_path, &text, kMaxRunFileBytes)).ok()) return s;
  if (!(s = PlanStartFromJson(text, start_path, &run.start)).ok()) return s;
  return run;
}

}  // namespace perch
