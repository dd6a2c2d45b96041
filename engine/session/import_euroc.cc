#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "engine/session/image_io.h"
#include "engine/session/importers.h"
#include "engine/session/session.h"
#include "engine/session/session_writer.h"

namespace perch {
namespace {

namespace fs = std::filesystem;

struct TimedPose {
  long long t_ns;
  Pose pose;
};

// Splits a CSV line (EuRoC uses ',' with optional spaces); '#' lines are headers.
std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream in(line);
  std::string item;
  while (std::getline(in, item, ',')) {
    item.erase(0, item.find_first_not_of(" \t\r"));
    item.erase(item.find_last_not_of(" \t\r") + 1);
    out.push_back(item);
  }
  return out;
}

// Calls `row` with the cells of every data line (neither empty nor a '#' header); anything
// `row` throws becomes an error naming the file, the line and the `expected` layout.
Status ForEachCsvRow(const fs::path& csv, const std::string& expected,
                     const std::function<void(const std::vector<std::string>&)>& row) {
  std::ifstream in(csv);
  if (!in) return NotFound(csv.string() + ": missing");
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#') continue;
    try {
      row(SplitCsv(line));
    } catch (const std::exception& e) {
      return InvalidArgument(csv.string() + ": line " + std::to_string(number) + ": " + e.what() +
                             " (expected " + expected + ")");
    }
  }
  return Status::Ok();
}

Status ReadCameraList(const fs::path& csv, std::vector<std::pair<long long, std::string>>* frames) {
  Status s = ForEachCsvRow(csv, "timestamp_ns, filename", [&](const std::vector<std::string>& c) {
    if (c.size() < 2) throw std::invalid_argument("too few columns");
    frames->emplace_back(std::stoll(c[0]), c[1]);
  });
  if (s.ok() && frames->empty()) return InvalidArgument(csv.string() + ": no frames");
  return s;
}

Status ReadPoses(const fs::path& csv, std::vector<TimedPose>* poses) {
  Status s = ForEachCsvRow(csv, "timestamp_ns, p x y z, q w x y z, ...", [&](const std::vector<std::string>& c) {
    if (c.size() < 8) throw std::invalid_argument("too few columns");
    TimedPose p;
    p.t_ns = std::stoll(c[0]);
    p.pose.translation = Eigen::Vector3d(std::stod(c[1]), std::stod(c[2]), std::stod(c[3]));
    Eigen::Quaterniond q(std::stod(c[4]), std::stod(c[5]), std::stod(c[6]), std::stod(c[7]));
    if (std::fabs(q.norm() - 1) > 1e-3) throw std::invalid_argument("not a unit quaternion");
    p.pose.rotation = q.normalized();
    if (!poses->empty() && p.t_ns <= poses->back().t_ns) throw std::invalid_argument("time goes backwards");
    poses->push_back(p);
  });
  if (s.ok() && poses->size() < 2) return InvalidArgument(csv.string() + ": fewer than two poses");
  return s;
}

// The body pose at t, interpolated between the bracketing records; false outside the record.
bool PoseAt(const std::vector<TimedPose>& poses, long long t_ns, Pose* out) {
  auto after = std::lower_bound(poses.begin(), poses.end(), t_ns,
                                [](const TimedPose& p, long long t) { return p.t_ns < t; });
  if (after == poses.end()) return false;
  if (after->t_ns == t_ns) {
    *out = after->pose;
    return true;
  }
  if (after == poses.begin()) return false;
  const TimedPose& before = *(after - 1);
  const double a = static_cast<double>(t_ns - before.t_ns) / static_cast<double>(after->t_ns - before.t_ns);
  *out = Interpolate(before.pose, after->pose, a);
  return true;
}

Status ReadSensorYaml(const fs::path& path, CameraModel* camera, Pose* body_from_camera) {
  try {
    const YAML::Node y = YAML::LoadFile(path.string());
    const std::vector<double> t = y["T_BS"]["data"].as<std::vector<double>>();
    if (t.size() != 16) return InvalidArgument(path.string() + ": T_BS: expected 16 numbers");
    Eigen::Matrix3d r;
    r << t[0], t[1], t[2], t[4], t[5], t[6], t[8], t[9], t[10];
    body_from_camera->rotation = Eigen::Quaterniond(r).normalized();
    body_from_camera->translation = Eigen::Vector3d(t[3], t[7], t[11]);
    const std::vector<int> size = y["resolution"].as<std::vector<int>>();
    const std::vector<double> k = y["intrinsics"].as<std::vector<double>>();
    if (size.size() != 2 || k.size() != 4) {
      return InvalidArgument(path.string() + ": resolution needs 2 and intrinsics 4 numbers");
    }
    *camera = CameraModel::Pinhole(size[0], size[1], k[0], k[1], k[2], k[3]);
    const std::string model = y["distortion_model"] ? y["distortion_model"].as<std::string>() : "none";
    const std::vector<double> d = y["distortion_coefficients"]
                                      ? y["distortion_coefficients"].as<std::vector<double>>()
                                      : std::vector<double>{};
    if (model == "radial-tangential" || model == "radtan") {
      if (d.size() != 4 && d.size() != 5) return InvalidArgument(path.string() + ": radial-tangential needs 4 or 5 coefficients");
    } else if (model == "equidistant") {
      if (d.size() != 4) return InvalidArgument(path.string() + ": equidistant needs 4 coefficients");
      camera->lens = LensModel::kEquidistant;
    } else if (model != "none") {
      return InvalidArgument(path.string() + ": distortion_model '" + model + "' is not supported");
    }
    for (std::size_t i = 0; i < d.size() && i < 5; ++i) camera->distortion[i] = d[i];
  } catch (const YAML::Exception& e) {
    return InvalidArgument(path.string() + ": " + e.what());
  }
  return Status::Ok();
}

}  // namespace

Status ImportEuroc(const std::string& source, const std::string& out,
                   const EurocImportOptions& options, ImportSummary* summary) {
  const fs::path root(source);
  const fs::path cam = root / options.camera;
  CameraModel camera;
  Pose body_from_camera;
  Status s = ReadSensorYaml(cam / "sensor.yaml", &camera, &body_from_camera);
  if (!s.ok()) return s;
  std::vector<std::pair<long long, std::string>> list;
  if (!(s = ReadCameraList(cam / "data.csv", &list)).ok()) return s;
  fs::path poses_csv;
  if (!options.poses_csv.empty()) {
    poses_csv = root / options.poses_csv;
  } else {
    for (const char* candidate : {"state_groundtruth_estimate0/data.csv", "vicon0/data.csv"}) {
      if (fs::is_regular_file(root / candidate)) {
        poses_csv = root / candidate;
        break;
      }
    }
    if (poses_csv.empty()) {
      return NotFound(source + ": no pose CSV (state_groundtruth_estimate0/data.csv or vicon0/data.csv); name one with --poses");
    }
  }
  std::vector<TimedPose> poses;
  if (!(s = ReadPoses(poses_csv, &poses)).ok()) return s;

  auto writer = SessionFolderWriter::Begin(out, options.overwrite);
  if (!writer.ok()) return writer.status();
  Session session;
  session.name = fs::path(out).filename().string();
  session.source = "perch import euroc " + source;
  session.camera = camera;
  session.camera_from_body = body_from_camera.Inverse();
  std::size_t done = 0;
  for (const auto& [t_ns, file] : list) {
    if (!(s = ImportStep(options.control, done++, list.size())).ok()) return s;
    Pose world_from_body;
    if (!PoseAt(poses, t_ns, &world_from_body)) {
      ++summary->skipped;
      continue;
    }
    const fs::path image = cam / "data" / file;
    ImageInfo info;
    s = ProbeImage(image.string(), &info);
    if (!s.ok()) return s;
    Frame frame;
    frame.id = std::to_string(t_ns);
    frame.timestamp_s = static_cast<double>(t_ns) * 1e-9;
    frame.image = "images/" + fs::path(file).filename().string();
    frame.world_from_camera = world_from_body * body_from_camera;
    std::error_code ec;
    fs::copy_file(image, (*writer)->Path(frame.image), ec);
    if (ec) return IoError(image.string() + ": cannot copy: " + ec.message());
    session.frames.push_back(frame);
  }
  if (session.frames.empty()) return FailedPrecondition(source + ": no frame lies within the pose record");
  if (summary->skipped > 0) {
    summary->warnings.push_back(std::to_string(summary->skipped) + " frames outside the pose record were skipped");
  }
  summary->frames = static_cast<int>(session.frames.size());
  return (*writer)->Commit(session);
}

Status ImportStep(const ImportControl& control, std::size_t i, std::size_t n) {
  if (control.cancel.cancelled()) return Cancelled("import cancelled at frame " + std::to_string(i));
  if (control.progress && n > 0) control.progress->OnProgress(static_cast<double>(i + 1) / n, "import");
  return Status::Ok();
}

}  // namespace perch
