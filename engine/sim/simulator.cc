#include "engine/sim/simulator.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "engine/core/file_util.h"
#include "engine/core/log.h"
#include "engine/session/image_io.h"
#include "engine/session/json_reader.h"
#include "engine/session/session_blocks.h"
#include "engine/session/session_writer.h"
#include "engine/sim/flight_recorder.h"
#include "engine/sim/random.h"

namespace perch::sim {
namespace {

namespace fs = std::filesystem;
using session_internal::Json;
using session_internal::JsonReader;

constexpr double kDegToRad = M_PI / 180.0;

bool ParseNumberList(const std::string& text, std::vector<double>* out) {
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      std::size_t used = 0;
      out->push_back(std::stod(item, &used));
      if (used != item.size()) return false;
    } catch (const std::exception&) {
      return false;
    }
  }
  return !out->empty();
}

}  // namespace

void SimulateOptions::VisitFields(OptionsVisitor& v) {
  v.Field("seed", seed, {"", "Seeds the pose errors and the sensor noise", 0, 2147483647});
  v.Field("altitude_m", altitude_m, {"m", "Camera height above the ground; 0 keeps the scenario's", 0, 1000});
  v.Field("frames", frames, {"", "Frames to render; 0 keeps the scenario's", 0, 1000000});
  v.Field("position_noise_m", position_noise_m, {"m", "Standard deviation of the estimator's position error", 0, 10});
  v.Field("rotation_noise_deg", rotation_noise_deg, {"deg", "Standard deviation of the estimator's attitude error", 0, 30});
  v.Field("noise_correlation_s", noise_correlation_s, {"s", "Correlation time of the pose errors", 0.001, 1000});
  v.Field("sensor_noise_dn", sensor_noise_dn, {"DN", "Gaussian sensor noise in grey levels", 0, 64});
  v.Field("vignetting", vignetting, {"", "Darkening at the image corners", 0, 0.9});
  v.Field("antialias", antialias, {"", "Supersample silhouettes (textures are always prefiltered)"});
  v.Field("saturated_patches", saturated_patches, {"", "Add the scenario's over-exposed patches (Fig. 8d)"});
  v.Field("distortion", distortion, {"", "Lens: pinhole, radtan:k1,k2,p1,p2[,k3], equidistant:k1..k4, cahvore:r0,r1,r2,e0,e1,e2,L"});
}

bool SimulateOptions::Check(std::string* error) const {
  if (!CheckFieldSpecs(*this, error)) return false;
  CameraModel camera = CameraModel::FromHorizontalFov(752, 480, 100);
  Scenario probe;
  SimulateOptions copy = *this;
  const Status s = MakeCamera(probe, copy, &camera);
  if (!s.ok()) {
    *error = "distortion: " + s.message();
    return false;
  }
  return true;
}

Status MakeCamera(const Scenario& scenario, const SimulateOptions& options, CameraModel* camera) {
  *camera = CameraModel::FromHorizontalFov(scenario.width, scenario.height, scenario.hfov_deg);
  const std::string& d = options.distortion;
  if (d.empty() || d == "pinhole") return Status::Ok();
  const auto colon = d.find(':');
  const std::string kind = d.substr(0, colon);
  std::vector<double> k;
  if (colon == std::string::npos || !ParseNumberList(d.substr(colon + 1), &k)) {
    return InvalidArgument("'" + d + "': expected KIND:comma-separated numbers");
  }
  if (kind == "radtan" && (k.size() == 4 || k.size() == 5)) {
    for (std::size_t i = 0; i < k.size(); ++i) camera->distortion[i] = k[i];
  } else if (kind == "equidistant" && k.size() == 4) {
    camera->lens = LensModel::kEquidistant;
    for (std::size_t i = 0; i < 4; ++i) camera->distortion[i] = k[i];
  } else if (kind == "cahvore" && k.size() == 7) {
    Cahvore m = Cahvore::FromPinhole(camera->fx, camera->fy, camera->cx, camera->cy);
    m.r = Eigen::Vector3d(k[0], k[1], k[2]);
    m.e = Eigen::Vector3d(k[3], k[4], k[5]);
    m.linearity = k[6];
    *camera = CameraModel::FromCahvore(scenario.width, scenario.height, m);
  } else {
    return InvalidArgument("'" + d + "': radtan takes 4 or 5 numbers, equidistant 4, cahvore 7");
  }
  return Status::Ok();
}

void ClosedLoopSetup::VisitFields(OptionsVisitor& v) {
  v.Field("start_position_m", start_position_m, {"m", "The body's position as the landing begins (world x, y, z)", -1e5, 1e5});
  v.Field("start_velocity_mps", start_velocity_mps, {"m/s", "The body's velocity as the landing begins", -100, 100});
  v.Field("start_yaw_deg", start_yaw_deg, {"deg", "The body's heading as the landing begins, from +x counter-clockwise", -360, 360});
  v.Field("landing_duration_s", landing_duration_s, {"s", "The time a landing is planned to take from the start", 1, 3600});
  v.Field("vision_rate_hz", vision_rate_hz, {"Hz", "Perception updates per second", 0.1, 120});
  v.Field("time_limit_s", time_limit_s, {"s", "A flight not landed by then ends unlanded", 1, 36000});
  v.Field("tracking_error_m", tracking_error_m, {"m", "Standard deviation of the vehicle's deviation from its plan, per axis", 0, 10});
  v.Field("tracking_correlation_s", tracking_correlation_s, {"s", "Correlation time of that deviation", 0.01, 100});
}

bool ClosedLoopSetup::Check(std::string* error) const { return CheckFieldSpecs(*this, error); }

Status LoadScenario(const std::string& path, Scenario* out) {
  std::string text;
  Status s = ReadFileToString(path, &text, std::size_t{16} << 20);
  if (!s.ok()) return s;
  ValidationReport report;
  JsonReader r(path, &report);
  Json j;
  try {
    j = Json::parse(text);
  } catch (const Json::exception& e) {
    return InvalidArgument(path + ": not valid JSON: " + e.what());
  }
  Scenario sc;
  sc.text = text;
  r.String(j, "name", "", &sc.name);
  r.String(j, "description", "", &sc.description, false);
  if (const Json* cam = r.Member(j, "camera", "", true)) {
    long long w = sc.width, h = sc.height;
    r.Integer(*cam, "width", "camera", &w);
    r.Integer(*cam, "height", "camera", &h);
    sc.width = static_cast<int>(w);
    sc.height = static_cast<int>(h);
    r.Number(*cam, "hfov_deg", "camera", &sc.hfov_deg);
    r.Number(*cam, "rate_hz", "camera", &sc.rate_hz);
    r.Number(*cam, "exposure_dn", "camera", &sc.exposure_dn, false);
    if (sc.exposure_dn <= 0) r.Error("camera.exposure_dn", "must be positive");
    if (w <= 0 || h <= 0 || w * h > kMaxImagePixels) r.Error("camera", "bad image size");
    if (sc.hfov_deg <= 0 || sc.hfov_deg >= 170) r.Error("camera.hfov_deg", "must be in (0, 170)");
    if (sc.rate_hz <= 0) r.Error("camera.rate_hz", "must be positive");
  }
  if (const Json* flight = r.Member(j, "flight", "", true)) {
    r.Number(*flight, "altitude_m", "flight", &sc.altitude_m);
    long long frames = sc.frames;
    r.Integer(*flight, "frames", "flight", &frames);
    sc.frames = static_cast<int>(frames);
    r.Number(*flight, "attitude_wobble_deg", "flight", &sc.attitude_wobble_deg, false);
    const Json* wps = r.Member(*flight, "waypoints_m", "flight", true);
    if (wps && wps->is_array() && wps->size() >= 2) {
      for (const Json& wp : *wps) {
        if (!wp.is_array() || wp.size() != 2 || !wp[0].is_number() || !wp[1].is_number()) {
          r.Error("flight.waypoints_m", "expected [x, y] pairs");
          break;
        }
        sc.waypoints_m.emplace_back(wp[0].get<double>(), wp[1].get<double>());
      }
    } else if (wps) {
      r.Error("flight.waypoints_m", "expected at least two [x, y] waypoints");
    }
  }
  r.Vector(j, "suggested_interest_point_m", "", 3, sc.suggested_interest_point_m.data());
  session_internal::ReadGeodeticOrigin(r, j, &sc.geodetic_origin);
  const Json* vehicle = r.Member(j, "vehicle", "", false);
  if (vehicle) session_internal::ReadOptionsBlock(r, *vehicle, "vehicle", &sc.vehicle);
  if (const Json* loop = r.Member(j, "closed_loop", "", false)) {
    sc.closed_loop.emplace();
    session_internal::ReadOptionsBlock(r, *loop, "closed_loop", &*sc.closed_loop);
    if (!sc.closed_loop->start_position_m) r.Error("closed_loop.start_position_m", "the start is required");
  }
  if (const Json* mask = r.Member(j, "safe_mask", "", true)) {
    if (mask->contains("vehicle_radius_m") && vehicle) {
      r.Error("safe_mask.vehicle_radius_m", "the vehicle's radius is vehicle.radius_m: give it once");
    } else if (mask->contains("vehicle_radius_m")) {  // a scenario file older than the vehicle block
      r.Number(*mask, "vehicle_radius_m", "safe_mask", &sc.vehicle.radius_m);
    }
    r.Number(*mask, "ground_cutoff_m", "safe_mask", &sc.ground_cutoff_m);
    r.Number(*mask, "planarity_tolerance_m", "safe_mask", &sc.planarity_tolerance_m);
  }
  if (const Json* evaluation = r.Member(j, "evaluation", "", false)) {
    sc.evaluation.emplace();
    r.String(*evaluation, "target", "evaluation", &sc.evaluation->target_label);
    r.String(*evaluation, "visible_when", "evaluation", &sc.evaluation->visible_when, false);
    if (sc.evaluation->visible_when != "whole_target" && sc.evaluation->visible_when != "part_of_safe_zone") {
      r.Error("evaluation.visible_when", "must be \"whole_target\" or \"part_of_safe_zone\", got \"" +
                                             sc.evaluation->visible_when + "\"");
    }
  }
  if (!report.ok()) return report.ToStatus();
  const Json* scene = r.Member(j, "scene", "", true);
  if (!scene) return report.ToStatus();
  s = ParseScene(scene->dump(), &sc.scene);
  if (!s.ok()) return InvalidArgument(path + ": " + s.message());
  if (sc.evaluation) {
    const auto& shapes = sc.scene.shapes;
    const std::string& target = sc.evaluation->target_label;
    if (std::none_of(shapes.begin(), shapes.end(), [&](const Shape& shape) { return shape.label == target; })) {
      return InvalidArgument(path + ": evaluation.target: no shape of the scene is labelled \"" + target + "\"");
    }
  }
  if (const Json* patches = r.Member(j, "saturated_patches", "", false)) {
    // Patches share the scene's materials: parse them as shapes of a copy of the scene.
    Json with_patches = *scene;
    with_patches["shapes"] = *patches;
    if (scene->contains("materials")) with_patches["materials"] = (*scene)["materials"];
    s = ParseScene(with_patches.dump(), &sc.saturated_patches);
    if (!s.ok()) return InvalidArgument(path + ": saturated_patches: " + s.message());
  }
  *out = std::move(sc);
  return Status::Ok();
}

Status FindScenarioFile(const std::string& name_or_path, const std::vector<std::string>& dirs,
                        std::string* path) {
  std::error_code ec;
  if (fs::is_regular_file(name_or_path, ec)) {
    *path = name_or_path;
    return Status::Ok();
  }
  for (const std::string& dir : dirs) {
    const fs::path candidate = fs::path(dir) / (name_or_path + ".json");
    if (fs::is_regular_file(candidate, ec)) {
      *path = candidate.string();
      return Status::Ok();
    }
  }
  std::string known;
  for (const std::string& n : ListScenarios(dirs)) known += (known.empty() ? "" : ", ") + n;
  return NotFound("no scenario '" + name_or_path + "' (known: " + (known.empty() ? "none found" : known) + ")");
}

std::vector<std::string> ListScenarios(const std::vector<std::string>& dirs) {
  std::vector<std::string> names;
  for (const std::string& dir : dirs) {
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
      if (entry.path().extension() == ".json") names.push_back(entry.path().stem().string());
    }
  }
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  return names;
}

std::vector<std::string> DefaultScenarioDirs() {
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("PERCH_SCENARIO_DIR"); env && *env) dirs.emplace_back(env);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) dirs.push_back((exe.parent_path().parent_path() / "share/perch/scenarios").string());
  return dirs;
}

Pose NadirMounting() {
  return {Eigen::Quaterniond(Eigen::Matrix3d(Eigen::Vector3d(1, -1, -1).asDiagonal())), Eigen::Vector3d::Zero()};
}

Pose TrueCameraPose(const Scenario& sc, double altitude_m, double t_s) {
  // The scenario's frame count and rate fix the speed (the whole polyline in that time); a
  // longer session flies back and forth along it at the same speed, a shorter one stops early.
  std::vector<double> cumulative{0};
  for (std::size_t i = 1; i < sc.waypoints_m.size(); ++i) {
    cumulative.push_back(cumulative.back() + (sc.waypoints_m[i] - sc.waypoints_m[i - 1]).norm());
  }
  const double length = std::max(1e-9, cumulative.back());
  const double speed = length * sc.rate_hz / std::max(1, sc.frames - 1);
  const double travelled = std::fmod(speed * t_s, 2 * length);
  const bool returning = travelled > length;
  const double s = returning ? 2 * length - travelled : travelled;
  std::size_t seg = 1;
  while (seg + 1 < sc.waypoints_m.size() && cumulative[seg] < s) ++seg;
  const Eigen::Vector2d a = sc.waypoints_m[seg - 1], b = sc.waypoints_m[seg];
  const double seg_length = std::max(1e-9, cumulative[seg] - cumulative[seg - 1]);
  const Eigen::Vector2d xy = a + (b - a) * std::clamp((s - cumulative[seg - 1]) / seg_length, 0.0, 1.0);
  const double heading = std::atan2(b.y() - a.y(), b.x() - a.x()) + (returning ? M_PI : 0.0);

  // Nadir camera: image x along the direction of flight, image y to its right, optical axis down.
  const double wobble = sc.attitude_wobble_deg * kDegToRad;
  const Eigen::Quaterniond rotation =
      Eigen::AngleAxisd(heading + 0.5 * wobble * std::sin(2 * M_PI * t_s / 5.7), Eigen::Vector3d::UnitZ()) *
      NadirMounting().rotation *  // a half turn about x: its own inverse, body_from_camera
      Eigen::AngleAxisd(wobble * std::sin(2 * M_PI * t_s / 3.1), Eigen::Vector3d::UnitX()) *
      Eigen::AngleAxisd(wobble * std::sin(2 * M_PI * t_s / 4.3 + 1.0), Eigen::Vector3d::UnitY());
  return {rotation.normalized(), Eigen::Vector3d(xy.x(), xy.y(), sc.scene.ground_z + altitude_m)};
}

Status SimulateSession(const Scenario& scenario_in, const SimulateOptions& options,
                       const std::string& out_folder, bool overwrite, ProgressObserver* progress,
                       const CancelToken& cancel) {
  std::string error;
  if (!options.Check(&error)) return InvalidArgument(error);
  Scenario sc = scenario_in;
  const int frame_count = options.frames > 0 ? options.frames : sc.frames;
  const double altitude = options.altitude_m > 0 ? options.altitude_m : sc.altitude_m;
  if (options.saturated_patches) {
    sc.scene.shapes.insert(sc.scene.shapes.end(), sc.saturated_patches.shapes.begin(),
                           sc.saturated_patches.shapes.end());
  }
  CameraModel camera;
  Status s = MakeCamera(sc, options, &camera);
  if (!s.ok()) return s;

  RenderOptions render;
  render.exposure_dn = sc.exposure_dn;
  render.noise_sigma_dn = options.sensor_noise_dn;
  render.vignetting = options.vignetting;
  render.antialias = options.antialias;
  char source[160];
  std::snprintf(source, sizeof source, "perch simulate %s --seed %d --altitude %.3f --frames %d",
                sc.name.c_str(), options.seed, altitude, frame_count);
  auto recorder_or = FlightRecorder::Begin(sc, camera, render, out_folder, overwrite, source);
  if (!recorder_or.ok()) return recorder_or.status();
  FlightRecorder& recorder = **recorder_or;
  const double dt = 1.0 / sc.rate_hz;
  PoseError pose_error(static_cast<uint64_t>(options.seed) * 2 + 1, options.position_noise_m, options.rotation_noise_deg,
                  options.noise_correlation_s, dt);
  for (int i = 0; i < frame_count; ++i) {
    if (cancel.cancelled()) return Cancelled("simulation cancelled at frame " + std::to_string(i));
    const double t = i * dt;
    const Pose truth_pose = TrueCameraPose(sc, altitude, t);
    s = recorder.Add(t, truth_pose, pose_error.Apply(truth_pose), pose_error.covariance(),
                     static_cast<uint64_t>(options.seed) * 1000003ULL + i);
    if (!s.ok()) return s;
    pose_error.Advance();
    if (progress) progress->OnProgress((i + 1.0) / frame_count, "simulate");
  }
  s = recorder.Commit();
  const SafeMap& safe_map = recorder.safe_map();
  if (s.ok()) {
    PERCH_LOG(kInfo, "sim") << "wrote " << frame_count << " frames of '" << sc.name << "' at "
                            << altitude << " m to " << out_folder << " (safe area "
                            << safe_map.SafeAreaM2() << " m^2)";
  }
  return s;
}

}  // namespace perch::sim
