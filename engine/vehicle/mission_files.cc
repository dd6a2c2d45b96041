#include "engine/vehicle/mission_files.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include <nlohmann/json.hpp>

namespace perch {
namespace {

using Json = nlohmann::ordered_json;

Json ItemJson(const MissionItem& item, int jump_id, bool amsl) {
  Json j;
  j["type"] = "SimpleItem";
  j["autoContinue"] = item.autocontinue;
  j["command"] = item.command;
  j["doJumpId"] = jump_id;
  j["frame"] = item.frame;
  j["params"] = {item.params[0], item.params[1], item.params[2], item.params[3],
                 item.latitude_deg, item.longitude_deg, item.altitude_m};
  // QGroundControl's own altitude keys: AltitudeMode 1 relative to home, 2 above mean sea level.
  j["Altitude"] = item.altitude_m;
  j["AltitudeMode"] = amsl ? 2 : 1;
  j["AMSLAltAboveTerrain"] = nullptr;
  return j;
}

Status Need(bool ok, const std::string& source, const std::string& what) {
  return ok ? Status::Ok() : InvalidArgument(source + ": " + what);
}

}  // namespace

std::string QgcPlanJson(const Mission& m, const std::vector<std::vector<Eigen::Vector2d>>& fences,
                        const ExportProvenance& p) {
  Json doc;
  doc["fileType"] = "Plan";
  doc["version"] = 1;
  doc["groundStation"] = p.generator;
  Json mission;
  mission["version"] = 2;
  mission["firmwareType"] = kMavAutopilotPx4;
  mission["vehicleType"] = kMavTypeQuadrotor;
  mission["cruiseSpeed"] = m.hover_speed_mps;
  mission["hoverSpeed"] = m.hover_speed_mps;
  mission["globalPlanAltitudeMode"] = m.amsl ? 2 : 1;
  mission["plannedHomePosition"] = {m.home.latitude_deg, m.home.longitude_deg, m.home.altitude_m};
  Json items = Json::array();
  for (std::size_t i = 0; i < m.items.size(); ++i) items.push_back(ItemJson(m.items[i], static_cast<int>(i) + 1, m.amsl));
  mission["items"] = items;
  doc["mission"] = mission;
  Json polygons = Json::array();
  for (const std::vector<Eigen::Vector2d>& fence : fences) {
    Json vertices = Json::array();
    for (const Eigen::Vector2d& v : fence) vertices.push_back({v.x(), v.y()});
    polygons.push_back({{"inclusion", true}, {"polygon", vertices}, {"version", 1}});
  }
  doc["geoFence"] = {{"version", 2}, {"circles", Json::array()}, {"polygons", polygons}};
  doc["rallyPoints"] = {{"version", 2}, {"points", Json::array()}};
  // Perch's own block: QGroundControl reads the keys above and no others.
  doc["perch"] = {{"generator", p.generator}, {"source", p.source}, {"objective", p.objective},
                  {"frame", p.frame + "; positions here are geodetic, altitudes " +
                                (m.amsl ? "above mean sea level" : "relative to home")},
                  {"t0_s", p.t0_s}, {"overridden_checks", p.overrides}};
  return doc.dump(2) + "\n";
}

StatusOr<Mission> ReadQgcPlan(const std::string& text, const std::string& source) {
  Json doc;
  try {
    doc = Json::parse(text);
  } catch (const Json::exception& e) {
    return InvalidArgument(source + ": not valid JSON: " + e.what());
  }
  Status s;
  if (!(s = Need(doc.is_object() && doc.value("fileType", "") == "Plan", source, "fileType: expected \"Plan\"")).ok()) return s;
  if (!(s = Need(doc.value("version", 0) == 1, source, "version: expected 1")).ok()) return s;
  const Json& m = doc.value("mission", Json());
  if (!(s = Need(m.is_object() && m.value("version", 0) == 2, source, "mission.version: expected 2")).ok()) return s;
  const Json& home = m.value("plannedHomePosition", Json());
  if (!(s = Need(home.is_array() && home.size() == 3, source, "mission.plannedHomePosition: expected [lat, lon, alt]")).ok()) return s;
  Mission out;
  try {
    out.home.latitude_deg = home[0].get<double>();
    out.home.longitude_deg = home[1].get<double>();
    out.home.altitude_m = home[2].get<double>();
    out.home.altitude_reference = "msl";
    out.hover_speed_mps = m.value("hoverSpeed", 0.0);
    out.amsl = m.value("globalPlanAltitudeMode", 1) == 2;
    const Json& items = m.value("items", Json());
    if (!(s = Need(items.is_array() && !items.empty(), source, "mission.items: expected at least one item")).ok()) return s;
    for (std::size_t i = 0; i < items.size(); ++i) {
      const Json& j = items[i];
      const std::string where = "mission.items[" + std::to_string(i) + "]";
      if (!(s = Need(j.value("type", "") == "SimpleItem", source, where + ".type: only SimpleItem is read")).ok()) return s;
      const Json& params = j.value("params", Json());
      if (!(s = Need(params.is_array() && params.size() == 7, source, where + ".params: expected 7 numbers")).ok()) return s;
      MissionItem item;
      item.command = j.at("command").get<int>();
      item.frame = j.at("frame").get<int>();
      item.autocontinue = j.at("autoContinue").get<bool>();
      for (int k = 0; k < 4; ++k) item.params[k] = params[k].is_number() ? params[k].get<double>() : NAN;
      item.latitude_deg = params[4].get<double>();
      item.longitude_deg = params[5].get<double>();
      item.altitude_m = params[6].get<double>();
      out.items.push_back(item);
    }
  } catch (const Json::exception& e) {
    return InvalidArgument(source + ": " + e.what());
  }
  return out;
}

std::string QgcWpl(const Mission& m) {
  std::ostringstream out;
  out << "QGC WPL 110\n";
  char row[512];
  // Row 0: the home position, current, MAV_FRAME_GLOBAL (its altitude above mean sea level).
  std::snprintf(row, sizeof row, "0\t1\t%d\t%d\t0\t0\t0\t0\t%.9f\t%.9f\t%.3f\t1\n", kMavFrameGlobal, kMavCmdNavWaypoint,
                m.home.latitude_deg, m.home.longitude_deg, m.home.altitude_m);
  out << row;
  for (std::size_t i = 0; i < m.items.size(); ++i) {
    const MissionItem& it = m.items[i];
    std::snprintf(row, sizeof row, "%zu\t0\t%d\t%d\t%.6f\t%.6f\t%.6f\t%.6f\t%.9f\t%.9f\t%.3f\t%d\n", i + 1, it.frame,
                  it.command, it.params[0], it.params[1], it.params[2], it.params[3], it.latitude_deg, it.longitude_deg,
                  it.altitude_m, it.autocontinue ? 1 : 0);
    out << row;
  }
  return out.str();
}

StatusOr<Mission> ReadQgcWpl(const std::string& text, const std::string& source) {
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line) || line.rfind("QGC WPL 110", 0) != 0) {
    return InvalidArgument(source + ": line 1: expected \"QGC WPL 110\"");
  }
  Mission out;
  int number = 1;
  bool have_home = false;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::vector<std::string> fields;
    std::stringstream row(line);
    std::string field;
    while (std::getline(row, field, '\t')) fields.push_back(field);
    const std::string where = source + ": line " + std::to_string(number);
    if (fields.size() != 12) return InvalidArgument(where + ": expected 12 tab-separated fields, got " + std::to_string(fields.size()));
    double v[12];
    for (int k = 0; k < 12; ++k) {
      char* end = nullptr;
      v[k] = std::strtod(fields[k].c_str(), &end);
      if (end == fields[k].c_str() || *end != '\0') return InvalidArgument(where + ": field " + std::to_string(k + 1) + " is not a number");
    }
    if (static_cast<int>(v[0]) != number - 2) return InvalidArgument(where + ": index " + fields[0] + ", expected " + std::to_string(number - 2));
    if (!have_home) {
      out.home.latitude_deg = v[8];
      out.home.longitude_deg = v[9];
      out.home.altitude_m = v[10];
      out.home.altitude_reference = "msl";
      have_home = true;
      continue;
    }
    MissionItem item;
    item.frame = static_cast<int>(v[2]);
    item.command = static_cast<int>(v[3]);
    item.params = {v[4], v[5], v[6], v[7]};
    item.latitude_deg = v[8];
    item.longitude_deg = v[9];
    item.altitude_m = v[10];
    item.autocontinue = v[11] != 0;
    out.amsl = item.frame == kMavFrameGlobal;
    out.items.push_back(item);
  }
  if (!have_home) return InvalidArgument(source + ": no home row (row 0)");
  if (out.items.empty()) return InvalidArgument(source + ": no mission items after the home row");
  return out;
}

StatusOr<std::vector<Eigen::Vector2d>> ReadGeoJsonPolygon(const std::string& text, const std::string& source) {
  Json doc;
  try {
    doc = Json::parse(text);
  } catch (const Json::exception& e) {
    return InvalidArgument(source + ": not valid JSON: " + e.what());
  }
  // Finds the first Polygon geometry, depth first.
  const Json* polygon = nullptr;
  std::vector<const Json*> stack{&doc};
  while (!stack.empty() && !polygon) {
    const Json* j = stack.back();
    stack.pop_back();
    if (!j->is_object()) continue;
    if (j->value("type", "") == "Polygon") polygon = j;
    if (j->contains("features") && (*j)["features"].is_array()) {
      for (auto it = (*j)["features"].rbegin(); it != (*j)["features"].rend(); ++it) stack.push_back(&*it);
    }
    if (j->contains("geometry")) stack.push_back(&(*j)["geometry"]);
  }
  if (!polygon) return InvalidArgument(source + ": no Polygon geometry");
  const Json& rings = polygon->value("coordinates", Json());
  if (!rings.is_array() || rings.empty() || !rings[0].is_array()) return InvalidArgument(source + ": Polygon.coordinates: expected rings of positions");
  std::vector<Eigen::Vector2d> out;
  for (const Json& position : rings[0]) {
    // GeoJSON positions are [longitude, latitude(, altitude)] (RFC 7946).
    if (!position.is_array() || position.size() < 2 || !position[0].is_number() || !position[1].is_number()) {
      return InvalidArgument(source + ": Polygon.coordinates[0]: expected [longitude, latitude] positions");
    }
    const double lon = position[0].get<double>(), lat = position[1].get<double>();
    if (std::fabs(lat) > 90 || std::fabs(lon) > 180) return InvalidArgument(source + ": a vertex is outside latitude [-90, 90] or longitude [-180, 180]");
    out.emplace_back(lat, lon);
  }
  if (out.size() >= 2 && out.front() == out.back()) out.pop_back();
  if (out.size() < 3) return InvalidArgument(source + ": the polygon needs at least three distinct vertices");
  return out;
}

}  // namespace perch
