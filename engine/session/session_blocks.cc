#include "engine/session/session_blocks.h"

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

}  // namespace perch::session_internal
