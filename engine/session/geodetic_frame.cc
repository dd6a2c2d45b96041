#include "engine/session/geodetic_frame.h"

#include <GeographicLib/LocalCartesian.hpp>

namespace perch {

// The tangent plane at the origin. GeographicLib's LocalCartesian works with heights above the
// ellipsoid; an MSL origin is taken as if it were one, which shifts only absolute altitudes
// (every altitude Perch writes is relative to the origin), never latitudes or longitudes beyond
// the plane's curvature over a few hundred metres.
struct GeodeticFrame::Plane {
  GeographicLib::LocalCartesian local;
};

GeodeticFrame::GeodeticFrame(const GeodeticOrigin& origin)
    : origin_(origin), plane_(std::make_unique<Plane>(Plane{GeographicLib::LocalCartesian(
                           origin.latitude_deg, origin.longitude_deg, origin.altitude_m)})) {}

GeodeticFrame::~GeodeticFrame() = default;

Geodetic GeodeticFrame::ToGeodetic(const Eigen::Vector3d& enu) const {
  Geodetic g;
  double h = 0;
  plane_->local.Reverse(enu.x(), enu.y(), enu.z(), g.latitude_deg, g.longitude_deg, h);
  g.altitude_m = h - origin_.altitude_m;
  return g;
}

Eigen::Vector3d GeodeticFrame::ToLocal(double latitude_deg, double longitude_deg, double relative_altitude_m) const {
  Eigen::Vector3d enu;
  plane_->local.Forward(latitude_deg, longitude_deg, origin_.altitude_m + relative_altitude_m, enu.x(), enu.y(),
                        enu.z());
  return enu;
}

}  // namespace perch
