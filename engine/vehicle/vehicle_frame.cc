#include "engine/vehicle/vehicle_frame.h"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace perch {

VehicleFrame::VehicleFrame(const ExportOptions& options)
    : ned_(options.frame == "ned"), offset_m_(options.local_offset_m.value_or(Eigen::Vector3d::Zero())) {}

Eigen::Vector3d VehicleFrame::Direction(const Eigen::Vector3d& enu) const {
  return ned_ ? Eigen::Vector3d(enu.y(), enu.x(), -enu.z()) : enu;
}

double VehicleFrame::ContinuousYaw(double enu_yaw_rad) const {
  // ENU yaw is counter-clockwise from east; NED yaw is clockwise from north.
  return ned_ ? M_PI / 2 - enu_yaw_rad : enu_yaw_rad;
}

double VehicleFrame::Yaw(double enu_yaw_rad) const {
  return ned_ ? std::remainder(ContinuousYaw(enu_yaw_rad), 2 * M_PI) : enu_yaw_rad;
}

double VehicleFrame::YawRate(double enu_yaw_rate) const { return ned_ ? -enu_yaw_rate : enu_yaw_rate; }

std::string VehicleFrame::Describe() const {
  char text[160];
  std::snprintf(text, sizeof text, "frame %s, Perch origin at (%.3f, %.3f, %.3f) m in it", ned_ ? "NED" : "ENU",
                offset_m_.x(), offset_m_.y(), offset_m_.z());
  return text;
}

Status ParseGeodeticOrigin(const std::string& text, GeodeticOrigin* origin) {
  std::istringstream in(text);
  GeodeticOrigin o;
  char c1 = 0, c2 = 0;
  if (!(in >> o.latitude_deg >> c1 >> o.longitude_deg >> c2 >> o.altitude_m) || c1 != ',' || c2 != ',' ||
      !(in >> std::ws).eof()) {
    return InvalidArgument("--origin " + text + ": expected LAT,LON,ALT (degrees, degrees, metres above mean sea level)");
  }
  if (!std::isfinite(o.latitude_deg) || std::fabs(o.latitude_deg) > 90) {
    return InvalidArgument("--origin " + text + ": latitude outside [-90, 90]");
  }
  if (!std::isfinite(o.longitude_deg) || std::fabs(o.longitude_deg) > 180) {
    return InvalidArgument("--origin " + text + ": longitude outside [-180, 180]");
  }
  if (!std::isfinite(o.altitude_m)) return InvalidArgument("--origin " + text + ": altitude is not finite");
  o.altitude_reference = "msl";
  *origin = o;
  return Status::Ok();
}

}  // namespace perch
