#include "engine/vehicle/setpoint_files.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <sstream>

#include <yaml-cpp/yaml.h>

namespace perch {
namespace {

std::string Join(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : ", ") + s;
  return out.empty() ? "none" : out;
}

}  // namespace

FlightPath InVehicleFrame(const FlightPath& path, const VehicleFrame& frame) {
  FlightPath out;
  out.until_s = path.until_s;
  // The frames are affine maps of the flat outputs: the constant coefficients map as a position
  // and a yaw, the others as their rates.
  for (const PolynomialTrajectory& s : path.segments) {
    std::array<Eigen::VectorXd, kFlatAxes> c;
    for (int a = 0; a < kFlatAxes; ++a) c[a].resize(s.order() + 1);
    for (int k = 0; k <= s.order(); ++k) {
      const Eigen::Vector3d enu(s.coefficients(kAxisX)[k], s.coefficients(kAxisY)[k], s.coefficients(kAxisZ)[k]);
      const Eigen::Vector3d local = k == 0 ? frame.Position(enu) : frame.Direction(enu);
      for (int a = 0; a < 3; ++a) c[a][k] = local[a];
      const double psi = s.coefficients(kAxisYaw)[k];
      c[kAxisYaw][k] = k == 0 ? frame.ContinuousYaw(psi) : frame.YawRate(psi);
    }
    out.segments.emplace_back(s.t0(), s.duration_s(), std::move(c));
  }
  return out;
}

std::string SetpointCsv(const FlightPath& path, const VehicleFrame& frame, double rate_hz,
                        const ExportProvenance& p) {
  std::ostringstream out;
  out << "# " << p.generator << " setpoints: " << frame.Describe() << "\n";
  out << "# source: " << p.source << "; objective: " << p.objective << "\n";
  char line[512];
  std::snprintf(line, sizeof line, "# rate %.6g Hz; t in s from the trajectory's start (t0 = %.6f s in the session); "
                "SI units, yaw in rad\n", rate_hz, p.t0_s);
  out << line;
  out << "# overridden checks: " << Join(p.overrides) << "\n";
  out << "t,x,y,z,yaw,vx,vy,vz,ax,ay,az\n";
  for (const TrajectorySample& s : path.Sample(1.0 / rate_hz)) {
    const Eigen::Vector3d pos = frame.Position(s.position.head<3>());
    const Eigen::Vector3d vel = frame.Direction(s.velocity.head<3>());
    const Eigen::Vector3d acc = frame.Direction(s.acceleration.head<3>());
    std::snprintf(line, sizeof line, "%.4f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n", s.t - path.t_begin(),
                  pos.x(), pos.y(), pos.z(), frame.Yaw(s.position[kAxisYaw]), vel.x(), vel.y(), vel.z(), acc.x(),
                  acc.y(), acc.z());
    out << line;
  }
  return out.str();
}

std::string PolynomialYaml(const FlightPath& path, const VehicleFrame& frame, const ExportProvenance& p) {
  const FlightPath local = InVehicleFrame(path, frame);
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  out << YAML::Key << "perch" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "generator" << YAML::Value << p.generator;
  out << YAML::Key << "source" << YAML::Value << p.source;
  out << YAML::Key << "objective" << YAML::Value << p.objective;
  out << YAML::Key << "frame" << YAML::Value << (frame.ned() ? "NED" : "ENU");
  out << YAML::Key << "perch_origin_in_frame_m" << YAML::Value << YAML::Flow << YAML::BeginSeq << frame.offset_m().x()
      << frame.offset_m().y() << frame.offset_m().z() << YAML::EndSeq;
  out << YAML::Key << "dimensions" << YAML::Value << "x, y, z (m), yaw (rad)";
  out << YAML::Key << "t0_s" << YAML::Value << p.t0_s;
  out << YAML::Key << "overridden_checks" << YAML::Value << YAML::Flow << p.overrides;
  out << YAML::EndMap;
  out << YAML::Key << "segments" << YAML::Value << YAML::BeginSeq;
  for (std::size_t i = 0; i < local.segments.size(); ++i) {
    const PolynomialTrajectory& s = local.segments[i];
    const double flown_s = local.until_s[i] - s.t0();
    out << YAML::BeginMap;
    out << YAML::Key << "N" << YAML::Value << s.order() + 1;
    out << YAML::Key << "D" << YAML::Value << static_cast<int>(kFlatAxes);
    out << YAML::Key << "time" << YAML::Value << static_cast<std::uint64_t>(std::llround(flown_s * 1e9))
        << YAML::Comment("[ns]");
    out << YAML::Key << "coefficients" << YAML::Value << YAML::BeginSeq;
    for (int a = 0; a < kFlatAxes; ++a) {
      out << YAML::Flow << YAML::BeginSeq;
      for (int k = 0; k <= s.order(); ++k) out << s.coefficients(a)[k];
      out << YAML::EndSeq;
    }
    out << YAML::EndSeq << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

StatusOr<FlightPath> ReadPolynomialYaml(const std::string& text, const std::string& source) {
  YAML::Node doc;
  try {
    doc = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return InvalidArgument(source + ": not valid YAML: " + e.what());
  }
  if (!doc.IsMap() || !doc["segments"] || !doc["segments"].IsSequence() || doc["segments"].size() == 0) {
    return InvalidArgument(source + ": segments: expected a non-empty sequence");
  }
  FlightPath path;
  double t = 0;
  try {
    for (std::size_t i = 0; i < doc["segments"].size(); ++i) {
      const YAML::Node s = doc["segments"][i];
      const std::string where = source + ": segments[" + std::to_string(i) + "]";
      if (!s["N"] || !s["D"] || !s["time"] || !s["coefficients"]) return InvalidArgument(where + ": needs N, D, time and coefficients");
      const int n = s["N"].as<int>(), d = s["D"].as<int>();
      if (d != kFlatAxes || n < 2 || n > 33) return InvalidArgument(where + ": expected D = 4 and N in [2, 33]");
      const double duration = static_cast<double>(s["time"].as<std::uint64_t>()) * 1e-9;
      if (!(duration > 0)) return InvalidArgument(where + ".time: must be positive");
      const YAML::Node rows = s["coefficients"];
      if (!rows.IsSequence() || static_cast<int>(rows.size()) != d) return InvalidArgument(where + ".coefficients: expected D rows");
      std::array<Eigen::VectorXd, kFlatAxes> c;
      for (int a = 0; a < d; ++a) {
        if (!rows[a].IsSequence() || static_cast<int>(rows[a].size()) != n) {
          return InvalidArgument(where + ".coefficients[" + std::to_string(a) + "]: expected N numbers");
        }
        c[a].resize(n);
        for (int k = 0; k < n; ++k) c[a][k] = rows[a][k].as<double>();
      }
      path.segments.emplace_back(t, duration, std::move(c));
      t += duration;
      path.until_s.push_back(t);
    }
  } catch (const YAML::Exception& e) {
    return InvalidArgument(source + ": " + e.what());
  }
  return path;
}

}  // namespace perch
