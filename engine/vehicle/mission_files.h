// Mission files: QGroundControl's .plan (JSON, its documented "Plan File Format": fileType,
// version 1, mission version 2 with SimpleItems, geoFence version 2, rallyPoints version 2) and
// the older plain-text QGC WPL 110 (12 tab-separated fields, row 0 the home position; mavlink.io's
// "File Formats"). Both read back into a Mission, for the round-trip tests and for a user who
// wants to check a file. And the geofence polygon of a GeoJSON file.
//
//   std::string plan = QgcPlanJson(mission, {fence_polygon_latlon}, provenance);
//   StatusOr<Mission> back = ReadQgcPlan(plan, "landing.plan");
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "engine/core/status.h"
#include "engine/vehicle/export_provenance.h"
#include "engine/vehicle/mission.h"

namespace perch {

// Each of `fences` holds the (latitude, longitude) vertices of an inclusion polygon.
std::string QgcPlanJson(const Mission& mission, const std::vector<std::vector<Eigen::Vector2d>>& fences,
                        const ExportProvenance& provenance);
StatusOr<Mission> ReadQgcPlan(const std::string& text, const std::string& source);

std::string QgcWpl(const Mission& mission);
StatusOr<Mission> ReadQgcWpl(const std::string& text, const std::string& source);

// The exterior ring of the first Polygon in a GeoJSON document (a FeatureCollection, a Feature or
// a bare geometry) as (latitude, longitude) vertices, the closing vertex dropped.
StatusOr<std::vector<Eigen::Vector2d>> ReadGeoJsonPolygon(const std::string& text, const std::string& source);

}  // namespace perch
