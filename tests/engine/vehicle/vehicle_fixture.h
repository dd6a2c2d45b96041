// A landing trajectory made by hand for the export tests: each axis a quintic from rest to rest
// (s0 + (sf - s0)(10 tau^3 - 15 tau^4 + 6 tau^5)), 10 m across and 2 m down over 10 s, well
// within the default vehicle's limits, landing on a confident site at the PX4 simulator's home.
#pragma once

#include <array>

#include "engine/vehicle/export_source.h"

namespace perch::testing {

inline PolynomialTrajectory RestToRest(double t0, const FlatVector& from, const FlatVector& to, double duration_s) {
  std::array<Eigen::VectorXd, kFlatAxes> c;
  for (int a = 0; a < kFlatAxes; ++a) {
    const double d = to[a] - from[a];
    const double t = duration_s;
    c[a] = Eigen::VectorXd::Zero(6);
    c[a][0] = from[a];
    c[a][3] = 10 * d / (t * t * t);
    c[a][4] = -15 * d / (t * t * t * t);
    c[a][5] = 6 * d / (t * t * t * t * t);
  }
  return PolynomialTrajectory(t0, duration_s, c);
}

inline GeodeticOrigin Px4Home() { return GeodeticOrigin{47.397742, 8.545594, 488.0, "msl"}; }

inline ExportSource LandingSource() {
  ExportSource s;
  s.input = s.trajectory_file = "test/trajectory.json";
  s.kind = "plan";
  s.objective = "J1";
  const FlatVector from(0, 0, 5, 0.2), to(8, 6, 3 + s.options.planning.touchdown_offset_m, 1.0);
  s.path.segments.push_back(RestToRest(20.0, from, to, 10.0));
  s.path.until_s.push_back(30.0);
  s.start.value = from;
  s.start_t = 20.0;
  s.start_source = "test";
  s.geodetic_origin = Px4Home();
  s.site = FieldSample{0.9, 100.0};
  s.site_source = "test field";
  return s;
}

}  // namespace perch::testing
