#include "engine/vehicle/mission.h"

#include <cmath>
#include <cstdio>

namespace perch {
namespace {

// Heading in degrees [0, 360), clockwise from north, of an ENU yaw (counter-clockwise from east).
double HeadingDeg(double enu_yaw_rad) {
  double h = std::fmod(90.0 - enu_yaw_rad * 180.0 / M_PI, 360.0);
  return h < 0 ? h + 360.0 : h;
}

MissionItem ItemAt(const TrajectorySample& s, const GeodeticFrame& geo, int command) {
  MissionItem item;
  item.command = command;
  const Geodetic g = geo.ToGeodetic(s.position.head<3>());
  item.latitude_deg = g.latitude_deg;
  item.longitude_deg = g.longitude_deg;
  item.altitude_m = g.altitude_m;
  item.params = {0, 0, 0, HeadingDeg(s.position[kAxisYaw])};
  return item;
}

}  // namespace

Mission MissionFromPath(const FlightPath& path, const GeodeticFrame& geo, const ExportOptions& options, bool amsl) {
  Mission mission;
  mission.home = geo.origin();
  mission.amsl = amsl;
  const std::vector<TrajectorySample> samples = path.Sample(0.01);
  double travelled = 0, since_last = 0;  // m along the path: in all, since the last waypoint
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (i > 0) {
      const double step = (samples[i].position.head<3>() - samples[i - 1].position.head<3>()).norm();
      travelled += step;
      since_last += step;
    }
    const bool last = i + 1 == samples.size();  // the landing's, below
    if (!last && (i == 0 || since_last >= options.waypoint_spacing_m)) {
      mission.items.push_back(ItemAt(samples[i], geo, kMavCmdNavWaypoint));
      since_last = 0;
    }
  }
  // The landing replaces a waypoint closer than half a spacing to it.
  const TrajectorySample& end = samples.back();
  if (mission.items.size() > 1 && since_last < 0.5 * options.waypoint_spacing_m) mission.items.pop_back();
  mission.items.push_back(ItemAt(end, geo, kMavCmdNavLand));
  mission.hover_speed_mps = path.duration_s() > 0 ? travelled / path.duration_s() : 0;
  if (amsl) {
    for (MissionItem& item : mission.items) {
      item.frame = kMavFrameGlobal;
      item.altitude_m += mission.home.altitude_m;
    }
  }
  return mission;
}

bool SameMission(const Mission& a, const Mission& b, std::string* difference) {
  char text[256];
  auto differ = [&](const char* what) {
    if (difference) *difference = what;
    return false;
  };
  if (a.amsl != b.amsl) return differ("one mission's altitudes are above mean sea level, the other's relative to home");
  if (std::abs(a.home.latitude_deg - b.home.latitude_deg) > 1e-7 ||
      std::abs(a.home.longitude_deg - b.home.longitude_deg) > 1e-7 || std::abs(a.home.altitude_m - b.home.altitude_m) > 1e-3) {
    return differ("the home position differs");
  }
  if (a.items.size() != b.items.size()) {
    std::snprintf(text, sizeof text, "%zu items against %zu", a.items.size(), b.items.size());
    return differ(text);
  }
  for (std::size_t i = 0; i < a.items.size(); ++i) {
    const MissionItem &x = a.items[i], &y = b.items[i];
    bool same = x.command == y.command && x.autocontinue == y.autocontinue &&
                std::abs(x.latitude_deg - y.latitude_deg) <= 1e-7 && std::abs(x.longitude_deg - y.longitude_deg) <= 1e-7 &&
                std::abs(x.altitude_m - y.altitude_m) <= 1e-3;
    for (int k = 0; k < 4; ++k) same = same && std::abs(x.params[k] - y.params[k]) <= 1e-4;
    if (!same) {
      std::snprintf(text, sizeof text, "item %zu differs: command %d/%d at (%.7f, %.7f, %.3f)/(%.7f, %.7f, %.3f)", i,
                    x.command, y.command, x.latitude_deg, x.longitude_deg, x.altitude_m, y.latitude_deg,
                    y.longitude_deg, y.altitude_m);
      return differ(text);
    }
  }
  return true;
}

}  // namespace perch
