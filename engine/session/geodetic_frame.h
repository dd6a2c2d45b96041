// Geodetic positions of the local world frame: WGS84 latitude and longitude and an altitude,
// through a local tangent plane at the session's geodetic origin (GeographicLib). Perch's world
// frame is local ENU with that origin at (0, 0, 0).
//
//   GeodeticFrame geo(*session.geodetic_origin);
//   Geodetic g = geo.ToGeodetic(enu);  // lat, lon, altitude above the origin
#pragma once

#include <memory>

#include <Eigen/Core>

#include "engine/session/session.h"

namespace perch {

struct Geodetic {
  double latitude_deg = 0, longitude_deg = 0;
  double altitude_m = 0;  // above the origin's altitude (relative to home)
};

class GeodeticFrame {
 public:
  explicit GeodeticFrame(const GeodeticOrigin& origin);
  ~GeodeticFrame();
  GeodeticFrame(const GeodeticFrame&) = delete;
  GeodeticFrame& operator=(const GeodeticFrame&) = delete;
  const GeodeticOrigin& origin() const { return origin_; }
  Geodetic ToGeodetic(const Eigen::Vector3d& enu) const;
  Eigen::Vector3d ToLocal(double latitude_deg, double longitude_deg, double relative_altitude_m) const;

 private:
  struct Plane;
  GeodeticOrigin origin_;
  std::unique_ptr<Plane> plane_;
};

}  // namespace perch
