#include "engine/session/session_blocks.h"

#include <cmath>

namespace perch::session_internal {

void ReadVehicleAndMission(JsonReader& r, const Json& doc, long long schema_version, Session* s) {
  if (schema_version < 2) {  // schema 1: the interest point was the only suggestion
    double p[3];
    if (r.Vector(doc, "suggested_interest_point_m", "", 3, p, false)) {
      s->mission.interest_point_m = Eigen::Vector3d(p[0], p[1], p[2]);
    }
    return;
  }
  if (r.Member(doc, "suggested_interest_point_m", "", false)) {
    r.Error("suggested_interest_point_m", "schema_version 2 keeps it as mission.interest_point_m");
  }
  if (const Json* vehicle = r.Member(doc, "vehicle", "", false)) {
    VehicleOptions v;  // keys the block leaves out keep the defaults
    if (ReadOptionsBlock(r, *vehicle, "vehicle", &v)) s->vehicle = v;
  }
  if (const Json* mission = r.Member(doc, "mission", "", false)) {
    MissionOptions m;
    if (!ReadOptionsBlock(r, *mission, "mission", &m)) return;
    if (mission->contains("first_frame")) {
      return r.Error("mission.first_frame", "where a run starts is the run's choice, not a session's suggestion");
    }
    MissionSuggestions& out = s->mission;
    if (mission->contains("interest_point_m")) out.interest_point_m = m.interest_point_m;
    if (mission->contains("ground_level_m")) out.ground_level_m = m.ground_level_m;
    if (mission->contains("ground_cutoff_m")) out.ground_cutoff_m = m.ground_cutoff_m;
    if (mission->contains("depth_accuracy_m")) out.depth_accuracy_m = m.depth_accuracy_m;
  }
}

void WriteVehicleAndMission(const Session& s, Json* doc) {
  if (s.vehicle) (*doc)["vehicle"] = Json::parse(OptionsToJson(*s.vehicle));
  const MissionSuggestions& m = s.mission;
  if (m.empty()) return;
  Json mission = Json::object();
  if (m.interest_point_m) mission["interest_point_m"] = VectorToJson(*m.interest_point_m);
  if (m.ground_level_m) mission["ground_level_m"] = *m.ground_level_m;
  if (m.ground_cutoff_m) mission["ground_cutoff_m"] = *m.ground_cutoff_m;
  if (m.depth_accuracy_m) mission["depth_accuracy_m"] = *m.depth_accuracy_m;
  (*doc)["mission"] = std::move(mission);
}

void ReadGeodeticOrigin(JsonReader& r, const Json& doc, std::optional<GeodeticOrigin>* origin) {
  const Json* geo = r.Member(doc, "geodetic_origin", "", false);
  if (!geo) return;
  GeodeticOrigin o;
  if (!geo->is_object()) {
    r.Error("geodetic_origin", "expected an object");
    return;
  }
  if (!(r.Number(*geo, "latitude_deg", "geodetic_origin", &o.latitude_deg) &
        r.Number(*geo, "longitude_deg", "geodetic_origin", &o.longitude_deg) &
        r.Number(*geo, "altitude_m", "geodetic_origin", &o.altitude_m))) {
    return;
  }
  bool ok = true;
  if (std::fabs(o.latitude_deg) > 90) ok = false, r.Error("geodetic_origin.latitude_deg", "outside [-90, 90]");
  if (std::fabs(o.longitude_deg) > 180) ok = false, r.Error("geodetic_origin.longitude_deg", "outside [-180, 180]");
  if (r.String(*geo, "altitude_reference", "geodetic_origin", &o.altitude_reference, false) &&
      o.altitude_reference != "ellipsoid" && o.altitude_reference != "msl") {
    ok = false;
    r.Error("geodetic_origin.altitude_reference", "must be 'ellipsoid' or 'msl'");
  }
  if (ok) *origin = o;
}

void WriteGeodeticOrigin(const std::optional<GeodeticOrigin>& origin, Json* doc) {
  if (!origin) return;
  (*doc)["geodetic_origin"] = {{"latitude_deg", origin->latitude_deg},
                               {"longitude_deg", origin->longitude_deg},
                               {"altitude_m", origin->altitude_m},
                               {"altitude_reference", origin->altitude_reference}};
}

}  // namespace perch::session_internal
