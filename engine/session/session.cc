#include "engine/session/session.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>

#include "engine/core/file_util.h"
#include "engine/session/image_io.h"
#include "engine/session/json_reader.h"
#include "engine/session/session_blocks.h"

namespace perch {
namespace {

namespace fs = std::filesystem;
using session_internal::Index;
using session_internal::Join;
using session_internal::Json;
using session_internal::JsonReader;
using session_internal::PoseToJson;
using session_internal::VectorToJson;

// session.json of a million frames is a few hundred MB; past 1 GiB it is not a session.
constexpr std::size_t kMaxSessionJsonBytes = std::size_t{1} << 30;

std::string StripPathPrefix(const std::string& message, const std::string& path) {
  return message.rfind(path + ": ", 0) == 0 ? message.substr(path.size() + 2) : message;
}

// nlohmann refuses numbers that overflow a double (1e999: the only way a non-finite value gets
// into JSON) without a position: find the literal to name its line and the key it belongs to.
std::string DescribeNumberOverflow(const std::string& text, const std::string& what) {
  const auto open = what.find('\'');
  const auto close = what.rfind('\'');
  if (open == std::string::npos || close <= open) return "not valid JSON: " + what;
  const std::string literal = what.substr(open + 1, close - open - 1);
  const auto at = text.find(literal);
  if (at == std::string::npos) return "non-finite number " + literal;
  const long line = 1 + std::count(text.begin(), text.begin() + static_cast<long>(at), '\n');
  std::string message = "non-finite number " + literal + " at line " + std::to_string(line);
  const auto colon = text.rfind("\":", at);
  if (colon != std::string::npos) {
    const auto key_start = text.rfind('"', colon - 1);
    if (key_start != std::string::npos) message += " (key '" + text.substr(key_start + 1, colon - key_start - 1) + "')";
  }
  return message;
}

// Parses a whole JSON file into `*doc`; problems go to the reader under the file's name.
bool ReadJsonFile(const std::string& path, JsonReader* reader, Json* doc) {
  std::string text;
  const Status s = ReadFileToString(path, &text, kMaxSessionJsonBytes);
  if (!s.ok()) {
    reader->Error("", StripPathPrefix(s.message(), path));
    return false;
  }
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) {
    reader->Error("", "empty file");
    return false;
  }
  try {
    *doc = Json::parse(text);
  } catch (const Json::out_of_range& e) {
    reader->Error("", DescribeNumberOverflow(text, e.what()));
    return false;
  } catch (const Json::exception& e) {
    std::string what = e.what();
    const auto pos = what.find("] ");
    reader->Error("", "not valid JSON (damaged or truncated?): " +
                          (pos == std::string::npos ? what : what.substr(pos + 2)));
    return false;
  }
  if (!doc->is_object()) {
    reader->Error("", "expected a JSON object at the top level");
    return false;
  }
  return true;
}

void ReadLens(JsonReader& r, const Json& camera, CameraModel* cam) {
  const Json* lens = r.Member(camera, "lens", "camera", false);
  if (!lens) return;
  if (!lens->is_object()) return r.Error("camera.lens", "expected an object");
  std::string model;
  if (!r.String(*lens, "model", "camera.lens", &model)) return;
  if (!ParseLensModel(model, &cam->lens)) {
    return r.Error("camera.lens.model", "unknown lens model '" + model +
                                            "' (known: pinhole, equidistant, cahvore)");
  }
  if (cam->lens == LensModel::kCahvore) {
    Cahvore& m = cam->cahvore;
    const char* names[] = {"c", "a", "h", "v", "o", "r", "e"};
    Eigen::Vector3d* vectors[] = {&m.c, &m.a, &m.h, &m.v, &m.o, &m.r, &m.e};
    for (int i = 0; i < 7; ++i) {
      if (!r.Vector(*lens, names[i], "camera.lens", 3, vectors[i]->data())) return;
    }
    r.Number(*lens, "linearity", "camera.lens", &m.linearity);
    if (std::fabs(m.a.norm() - 1) > 1e-6) r.Error("camera.lens.a", "the axis A must be a unit vector");
    if (std::fabs(m.o.norm() - 1) > 1e-6) r.Error("camera.lens.o", "the optical axis O must be a unit vector");
    double fx, fy, cx, cy;
    m.Linearize(&fx, &fy, &cx, &cy);
    if (std::fabs(fx - cam->fx) > 1e-6 * fx || std::fabs(fy - cam->fy) > 1e-6 * fy ||
        std::fabs(cx - cam->cx) > 1e-6 * fx || std::fabs(cy - cam->cy) > 1e-6 * fy) {
      r.Error("camera.intrinsics", "differ from the CAHVORE model's linearisation (fx " +
                                       std::to_string(fx) + ", fy " + std::to_string(fy) + ")");
    }
    return;
  }
  const Json* coefficients = r.Member(*lens, "coefficients", "camera.lens", true);
  if (!coefficients) return;
  const std::size_t n = coefficients->is_array() ? coefficients->size() : 0;
  const bool pinhole = cam->lens == LensModel::kPinhole;
  if (!coefficients->is_array() || (pinhole ? (n != 4 && n != 5) : n != 4)) {
    return r.Error("camera.lens.coefficients",
                   pinhole ? "expected 4 or 5 numbers (k1, k2, p1, p2[, k3])"
                           : "expected 4 numbers (k1, k2, k3, k4)");
  }
  double k[5] = {0, 0, 0, 0, 0};
  if (!r.Vector(*lens, "coefficients", "camera.lens", static_cast<int>(n), k)) return;
  for (std::size_t i = 0; i < 5; ++i) cam->distortion[i] = k[i];
}

void ReadCamera(JsonReader& r, const Json& doc, Session* s) {
  const Json* camera = r.Member(doc, "camera", "", true);
  if (!camera) return;
  if (!camera->is_object()) return r.Error("camera", "expected an object");
  CameraModel& cam = s->camera;
  long long w = 0, h = 0;
  const bool have_size = r.Integer(*camera, "width", "camera", &w) &&
                         r.Integer(*camera, "height", "camera", &h);
  if (have_size) {
    if (w <= 0 || h <= 0) {
      r.Error("camera", "width and height must be positive");
    } else if (w * h > kMaxImagePixels) {
      r.Error("camera", std::to_string(w) + "x" + std::to_string(h) +
                            " is more than 2^28 pixels: not a camera this tool reads");
    } else {
      cam.width = static_cast<int>(w);
      cam.height = static_cast<int>(h);
    }
  }
  r.Boolean(*camera, "calibrated", "camera", &s->intrinsics_calibrated, false);
  const Json* intrinsics = r.Member(*camera, "intrinsics", "camera", true);
  if (intrinsics) {
    if (!intrinsics->is_object()) {
      r.Error("camera.intrinsics", "expected an object");
    } else {
      const bool ok = r.Number(*intrinsics, "fx", "camera.intrinsics", &cam.fx) &
                      r.Number(*intrinsics, "fy", "camera.intrinsics", &cam.fy) &
                      r.Number(*intrinsics, "cx", "camera.intrinsics", &cam.cx) &
                      r.Number(*intrinsics, "cy", "camera.intrinsics", &cam.cy);
      if (ok) {
        if (cam.fx <= 0) r.Error("camera.intrinsics.fx", "focal length must be positive");
        if (cam.fy <= 0) r.Error("camera.intrinsics.fy", "focal length must be positive");
        if (cam.width > 0 && (cam.cx < -0.5 || cam.cx > cam.width - 0.5)) {
          r.Error("camera.intrinsics.cx", "principal point outside the image");
        }
        if (cam.height > 0 && (cam.cy < -0.5 || cam.cy > cam.height - 0.5)) {
          r.Error("camera.intrinsics.cy", "principal point outside the image");
        }
      }
    }
  }
  ReadLens(r, *camera, &cam);
}

void ReadOptionalTop(JsonReader& r, const Json& doc, Session* s) {
  r.String(doc, "name", "", &s->name, false);
  r.String(doc, "source", "", &s->source, false);
  r.ReadPose(doc, "camera_from_body", "", &s->camera_from_body, false);
  session_internal::ReadGeodeticOrigin(r, doc, &s->geodetic_origin);
}

// Checks one image file of the session: inside the folder, readable, complete, the right size.
void CheckImage(JsonReader& r, const std::string& folder, const std::string& field,
                const std::string& relative, const CameraModel& cam, const LoadOptions& options,
                const char* expected_format = nullptr) {
  std::string absolute;
  Status s = ResolveInsideFolder(folder, relative, &absolute);
  if (!s.ok()) return r.Error(field, s.message());
  if (!options.check_images) return;
  // Decoding probes too: either way the file is read once.
  ImageInfo info;
  cv::Mat decoded;
  s = options.decode_images ? DecodeImage(absolute, false, &decoded, &info) : ProbeImage(absolute, &info);
  if (!s.ok()) {
    const std::string why = StripPathPrefix(s.message(), absolute);
    return r.Error(field, relative + ": " + (s.code() == StatusCode::kNotFound ? "missing" : why));
  }
  if (expected_format && info.format != expected_format) {
    return r.Error(field, relative + ": expected a " + expected_format + " file, found " + info.format);
  }
  if (cam.width > 0 && (info.width != cam.width || info.height != cam.height)) {
    return r.Error(field, relative + ": image is " + std::to_string(info.width) + "x" +
                              std::to_string(info.height) + ", the camera is " +
                              std::to_string(cam.width) + "x" + std::to_string(cam.height));
  }
}

void ReadFrames(JsonReader& r, const Json& doc, const LoadOptions& options, Session* s) {
  const Json* frames = r.Member(doc, "frames", "", true);
  if (!frames) return;
  if (!frames->is_array()) return r.Error("frames", "expected an array");
  if (frames->empty()) return r.Error("frames", "no frames");
  if (static_cast<long long>(frames->size()) > kMaxFrames) {
    return r.Error("frames", std::to_string(frames->size()) + " frames: more than 10^6");
  }
  std::set<std::string> ids, images;
  s->frames.reserve(frames->size());
  // Pose jumps are summarised in one warning: a photo survey has one between every pair.
  int jumps = 0;
  double largest_jump = 0;
  std::string first_jump;
  for (std::size_t i = 0; i < frames->size(); ++i) {
    const Json& f = (*frames)[i];
    const std::string path = Index("frames", i);
    if (!f.is_object()) {
      r.Error(path, "expected an object");
      continue;
    }
    Frame frame;
    // `&`, not `&&`: every missing or mistyped field is reported, not only the first.
    const bool ok = r.String(f, "id", path, &frame.id) &
                    r.Number(f, "timestamp_s", path, &frame.timestamp_s) &
                    r.String(f, "image", path, &frame.image) &
                    r.ReadPose(f, "world_from_camera", path, &frame.world_from_camera);
    std::array<double, 36> covariance;
    if (r.Vector(f, "covariance", path, 36, covariance.data(), false)) frame.covariance = covariance;
    if (!ok) continue;
    if (frame.id.empty()) r.Error(Join(path, "id"), "empty");
    if (!ids.insert(frame.id).second) r.Error(Join(path, "id"), "duplicated frame id '" + frame.id + "'");
    if (!images.insert(frame.image).second) {
      r.Error(Join(path, "image"), "image '" + frame.image + "' used by an earlier frame too");
    }
    if (!s->frames.empty()) {
      const Frame& prev = s->frames.back();
      if (frame.timestamp_s <= prev.timestamp_s) {
        r.Error(Join(path, "timestamp_s"),
                frame.timestamp_s == prev.timestamp_s ? "repeats the previous frame's timestamp"
                                                      : "goes backwards from the previous frame");
      }
      const double jump = (frame.world_from_camera.translation - prev.world_from_camera.translation).norm();
      const double dt = frame.timestamp_s - prev.timestamp_s;
      if (jump > kPoseJumpWarningM && jump > kPoseJumpWarningSpeedMps * dt) {
        if (jumps == 0) first_jump = path;
        ++jumps;
        largest_jump = std::max(largest_jump, jump);
      }
    }
    CheckImage(r, s->folder, Join(path, "image"), frame.image, s->camera, options);
    s->frames.push_back(std::move(frame));
  }
  if (jumps > 0) {
    char text[160];
    std::snprintf(text, sizeof text,
                  "the pose jumps more than %.0f m (faster than %.0f m/s) from the previous frame %d time%s (largest %.1f m)",
                  kPoseJumpWarningM, kPoseJumpWarningSpeedMps, jumps, jumps == 1 ? "" : "s", largest_jump);
    r.Warning(Join(first_jump, "world_from_camera"), text);
  }
}

void ReadGroundTruth(JsonReader& session_reader, const Json& doc, const LoadOptions& options,
                     ValidationReport* report, Session* s) {
  std::string relative;
  if (!session_reader.String(doc, "ground_truth", "", &relative, false)) return;
  std::string path;
  const Status inside = ResolveInsideFolder(s->folder, relative, &path);
  if (!inside.ok()) return session_reader.Error("ground_truth", inside.message());
  JsonReader r((fs::path(s->folder) / relative).string(), report);
  Json gt;
  if (!ReadJsonFile(path, &r, &gt)) return;
  GroundTruth truth;
  r.String(gt, "scene", "", &truth.scene);
  if (!truth.scene.empty()) {
    std::string scene_path;
    const Status st = ResolveInsideFolder(s->folder, truth.scene, &scene_path);
    if (!st.ok()) r.Error("scene", st.message());
    else if (!fs::is_regular_file(scene_path)) r.Error("scene", truth.scene + ": missing");
  }
  if (const Json* mask = r.Member(gt, "safe_mask", "", true)) {
    r.Number(*mask, "vehicle_radius_m", "safe_mask", &truth.vehicle_radius_m);
    r.Number(*mask, "ground_cutoff_m", "safe_mask", &truth.ground_cutoff_m);
    r.Number(*mask, "planarity_tolerance_m", "safe_mask", &truth.planarity_tolerance_m);
    r.Number(*mask, "ground_level_m", "safe_mask", &truth.ground_level_m);
  }
  const Json* frames = r.Member(gt, "frames", "", true);
  if (!frames) return;
  if (!frames->is_array() || frames->size() != s->frames.size()) {
    return r.Error("frames", "expected one entry per session frame (" +
                                 std::to_string(s->frames.size()) + ")");
  }
  for (std::size_t i = 0; i < frames->size(); ++i) {
    const Json& f = (*frames)[i];
    const std::string field = Index("frames", i);
    GroundTruthFrame frame;
    if (!(r.ReadPose(f, "world_from_camera", field, &frame.world_from_camera) &
          r.String(f, "depth", field, &frame.depth) &
          r.String(f, "safe_mask", field, &frame.safe_mask))) {
      continue;
    }
    CheckImage(r, s->folder, Join(field, "depth"), frame.depth, s->camera, options, "pfm");
    CheckImage(r, s->folder, Join(field, "safe_mask"), frame.safe_mask, s->camera, options, "png");
    truth.frames.push_back(std::move(frame));
  }
  if (r.errors() == 0) s->ground_truth = std::move(truth);
}

Json CameraToJson(const Session& s) {
  const CameraModel& c = s.camera;
  Json lens{{"model", LensModelName(c.lens)}};
  if (c.lens == LensModel::kCahvore) {
    const Cahvore& m = c.cahvore;
    lens["c"] = VectorToJson(m.c);
    lens["a"] = VectorToJson(m.a);
    lens["h"] = VectorToJson(m.h);
    lens["v"] = VectorToJson(m.v);
    lens["o"] = VectorToJson(m.o);
    lens["r"] = VectorToJson(m.r);
    lens["e"] = VectorToJson(m.e);
    lens["linearity"] = m.linearity;
  } else {
    const int n = c.lens == LensModel::kPinhole ? 5 : 4;
    lens["coefficients"] = Json(std::vector<double>(c.distortion.begin(), c.distortion.begin() + n));
  }
  return Json{{"width", c.width},
              {"height", c.height},
              {"calibrated", s.intrinsics_calibrated},
              {"intrinsics", {{"fx", c.fx}, {"fy", c.fy}, {"cx", c.cx}, {"cy", c.cy}}},
              {"lens", lens}};
}

}  // namespace

std::string Problem::ToString() const {
  std::string out = file + ": ";
  if (!field.empty()) out += field + ": ";
  if (severity == Severity::kWarning) out += "warning: ";
  return out + message;
}

bool ValidationReport::ok() const { return errors() == 0; }

int ValidationReport::errors() const {
  int n = 0;
  for (const Problem& p : problems) n += p.severity == Severity::kError;
  return n;
}

Status ValidationReport::ToStatus() const {
  if (ok()) return Status::Ok();
  std::string message;
  for (const Problem& p : problems) message += (message.empty() ? "" : "\n") + p.ToString();
  return InvalidArgument(message);
}

int ValidationReport::warnings() const {
  return static_cast<int>(problems.size()) - errors();
}

std::optional<Session> LoadSession(const std::string& folder, ValidationReport* report,
                                   const LoadOptions& options) {
  const std::string file = (fs::path(folder) / kSessionFileName).string();
  JsonReader r(file, report);
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) {
    report->problems.push_back({Severity::kError, folder, "", "not a session folder (no such folder)"});
    return std::nullopt;
  }
  if (!fs::exists(file, ec)) {
    r.Error("", "missing: a session folder holds a session.json");
    return std::nullopt;
  }
  Json doc;
  if (!ReadJsonFile(file, &r, &doc)) return std::nullopt;

  Session s;
  s.folder = folder;
  long long version = 0;
  if (!r.Integer(doc, "schema_version", "", &version)) return std::nullopt;
  if (version < kOldestSessionSchemaVersion || version > kSessionSchemaVersion) {
    r.Error("schema_version", "unknown schema_version " + std::to_string(version) + " (this build reads " +
                                  std::to_string(kOldestSessionSchemaVersion) + " to " +
                                  std::to_string(kSessionSchemaVersion) + ")");
    return std::nullopt;
  }
  s.schema_version = static_cast<int>(version);
  ReadCamera(r, doc, &s);
  ReadOptionalTop(r, doc, &s);
  session_internal::ReadVehicleAndMission(r, doc, version, &s);
  ReadFrames(r, doc, options, &s);
  if (r.errors() == 0) ReadGroundTruth(r, doc, options, report, &s);
  if (!report->ok()) return std::nullopt;
  return s;
}

std::string SessionToJson(const Session& s) {
  Json doc{{"schema_version", kSessionSchemaVersion}, {"name", s.name}, {"source", s.source}};
  doc["camera"] = CameraToJson(s);
  doc["camera_from_body"] = PoseToJson(s.camera_from_body);
  session_internal::WriteGeodeticOrigin(s.geodetic_origin, &doc);
  session_internal::WriteVehicleAndMission(s, &doc);
  if (s.ground_truth) doc["ground_truth"] = "ground_truth/ground_truth.json";
  Json frames = Json::array();
  for (const Frame& f : s.frames) {
    Json j{{"id", f.id}, {"timestamp_s", f.timestamp_s}, {"image", f.image},
           {"world_from_camera", PoseToJson(f.world_from_camera)}};
    if (f.covariance) j["covariance"] = Json(std::vector<double>(f.covariance->begin(), f.covariance->end()));
    frames.push_back(std::move(j));
  }
  doc["frames"] = std::move(frames);
  return doc.dump(1) + "\n";
}

std::string GroundTruthToJson(const GroundTruth& t) {
  Json doc{{"scene", t.scene},
           {"safe_mask",
            {{"vehicle_radius_m", t.vehicle_radius_m},
             {"ground_cutoff_m", t.ground_cutoff_m},
             {"planarity_tolerance_m", t.planarity_tolerance_m},
             {"ground_level_m", t.ground_level_m}}}};
  Json frames = Json::array();
  for (const GroundTruthFrame& f : t.frames) {
    frames.push_back({{"world_from_camera", PoseToJson(f.world_from_camera)},
                      {"depth", f.depth},
                      {"safe_mask", f.safe_mask}});
  }
  doc["frames"] = std::move(frames);
  return doc.dump(1) + "\n";
}

Status WriteSessionJson(const Session& session, const std::string& folder) {
  if (session.ground_truth) {
    std::error_code ec;
    fs::create_directories(fs::path(folder) / "ground_truth", ec);
    const Status s = WriteFileAtomically((fs::path(folder) / "ground_truth/ground_truth.json").string(),
                                         GroundTruthToJson(*session.ground_truth));
    if (!s.ok()) return s;
  }
  return WriteFileAtomically((fs::path(folder) / kSessionFileName).string(), SessionToJson(session));
}

std::string SensorRigToJson(const Session& session) {
  Json j{{"name", session.name}, {"camera", CameraToJson(session)},
         {"camera_from_body", PoseToJson(session.camera_from_body)}};
  session_internal::WriteGeodeticOrigin(session.geodetic_origin, &j);
  return j.dump(2) + "\n";
}

Status SensorRigFromJson(const std::string& json_text, const std::string& source, Session* session) {
  Json doc;
  try {
    doc = Json::parse(json_text);
  } catch (const Json::exception& e) {
    return InvalidArgument(source + ": not valid JSON: " + e.what());
  }
  ValidationReport report;
  JsonReader r(source, &report);
  if (!doc.is_object()) return InvalidArgument(source + ": expected an object");
  Session candidate = *session;
  r.String(doc, "name", "", &candidate.name, false);
  ReadCamera(r, doc, &candidate);
  r.ReadPose(doc, "camera_from_body", "", &candidate.camera_from_body, true);
  session_internal::ReadGeodeticOrigin(r, doc, &candidate.geodetic_origin);
  if (!report.ok()) return report.ToStatus();
  *session = std::move(candidate);
  return Status::Ok();
}

}  // namespace perch
