// The export's frames and files: ENU and NED with an offset, geodetic positions, the setpoint CSV,
// the polynomial YAML (read back with yaml-cpp, re-evaluating to the same positions within 1e-9),
// the QGroundControl .plan and the QGC WPL 110 (parsed back to the same mission), the GeoJSON
// fence, and every way a file read back can be wrong.
#include <cmath>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/vehicle/exporter.h"
#include "engine/vehicle/mission_files.h"
#include "engine/vehicle/setpoint_files.h"
#include "engine/vehicle/vehicle_frame.h"
#include "tests/engine/vehicle/vehicle_fixture.h"

namespace perch {
namespace {

using ::testing::HasSubstr;

ExportOptions Ned(const Eigen::Vector3d& offset) {
  ExportOptions o;
  o.frame = "ned";
  o.local_offset_m = offset;
  return o;
}

TEST(VehicleFrameTest, NedSwapsTheAxesFlipsUpAndTurnsYawClockwiseFromNorth) {
  const VehicleFrame frame(Ned(Eigen::Vector3d(1, 2, 3)));
  EXPECT_TRUE(frame.Position(Eigen::Vector3d(10, 20, 5)).isApprox(Eigen::Vector3d(21, 12, -2)));
  EXPECT_TRUE(frame.Direction(Eigen::Vector3d(1, 0, 0)).isApprox(Eigen::Vector3d(0, 1, 0)));  // east
  EXPECT_NEAR(frame.Yaw(0.0), M_PI / 2, 1e-12);       // facing east: heading 90 degrees
  EXPECT_NEAR(frame.Yaw(M_PI / 2), 0.0, 1e-12);       // facing north
  EXPECT_NEAR(frame.YawRate(0.1), -0.1, 1e-12);
  EXPECT_THAT(frame.Describe(), HasSubstr("frame NED, Perch origin at (1.000, 2.000, 3.000) m"));
  const VehicleFrame enu{ExportOptions{}};
  EXPECT_TRUE(enu.Position(Eigen::Vector3d(10, 20, 5)).isApprox(Eigen::Vector3d(10, 20, 5)));
}

TEST(VehicleFrameTest, GeodeticPositionsRoundTripAndPointTheRightWay) {
  const GeodeticFrame geo(testing::Px4Home());
  const Geodetic north = geo.ToGeodetic(Eigen::Vector3d(0, 111.2, 10));
  EXPECT_NEAR(north.latitude_deg - 47.397742, 0.001, 2e-5);  // 111 m is about a thousandth of a degree
  EXPECT_NEAR(north.longitude_deg, 8.545594, 1e-9);
  EXPECT_NEAR(north.altitude_m, 10, 1e-3);  // relative to home
  const Eigen::Vector3d p(35.5, -12.25, 7.0);
  const Geodetic g = geo.ToGeodetic(p);
  EXPECT_GT(g.longitude_deg, 8.545594);  // east of home
  EXPECT_LT((geo.ToLocal(g.latitude_deg, g.longitude_deg, g.altitude_m) - p).norm(), 1e-6);
}

TEST(VehicleFrameTest, AnOriginIsParsedOrRefusedWithTheReason) {
  GeodeticOrigin o;
  ASSERT_TRUE(ParseGeodeticOrigin("47.5,8.25,400", &o).ok());
  EXPECT_DOUBLE_EQ(o.latitude_deg, 47.5);
  EXPECT_EQ(o.altitude_reference, "msl");
  EXPECT_THAT(ParseGeodeticOrigin("47.5,8.25", &o).message(), HasSubstr("expected LAT,LON,ALT"));
  EXPECT_THAT(ParseGeodeticOrigin("95,8,0", &o).message(), HasSubstr("latitude outside"));
  EXPECT_THAT(ParseGeodeticOrigin("45,181,0", &o).message(), HasSubstr("longitude outside"));
  EXPECT_THAT(ParseGeodeticOrigin("45,8,0x", &o).message(), HasSubstr("expected LAT,LON,ALT"));
}

ExportProvenance Provenance() {
  ExportProvenance p;
  p.generator = "Perch test";
  p.source = "test/trajectory.json";
  p.objective = "J1";
  p.t0_s = 20.0;
  p.overrides = {"site"};
  return p;
}

TEST(SetpointFilesTest, TheCsvSaysItsFrameAndSamplesAtTheRate) {
  const ExportSource s = testing::LandingSource();
  const VehicleFrame frame(Ned(Eigen::Vector3d::Zero()));
  const std::string csv = SetpointCsv(s.path, frame, 20.0, Provenance());
  EXPECT_THAT(csv, HasSubstr("# Perch test setpoints: frame NED"));
  EXPECT_THAT(csv, HasSubstr("# overridden checks: site"));
  std::istringstream in(csv);
  std::string line, header;
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header.empty()) {
      header = line;
      continue;
    }
    std::vector<double> row;
    std::stringstream fields(line);
    std::string f;
    while (std::getline(fields, f, ',')) row.push_back(std::stod(f));
    rows.push_back(row);
  }
  EXPECT_EQ(header, "t,x,y,z,yaw,vx,vy,vz,ax,ay,az");
  ASSERT_EQ(rows.size(), 201u);  // 10 s at 20 Hz and the end
  EXPECT_DOUBLE_EQ(rows[1][0], 0.05);
  // Mid-way, NED: x is north (ENU y), z is down.
  const TrajectorySample mid = s.path.SampleAt(25.0);
  EXPECT_NEAR(rows[100][1], mid.position.y(), 1e-6);
  EXPECT_NEAR(rows[100][2], mid.position.x(), 1e-6);
  EXPECT_NEAR(rows[100][3], -mid.position.z(), 1e-6);
  EXPECT_NEAR(rows[100][6], mid.velocity.x(), 1e-6);  // vy (east)
  EXPECT_NEAR(rows.back()[5], 0.0, 1e-9);              // at rest at the end
}

TEST(SetpointFilesTest, TheYamlReadsBackToTheSamePositionsWithin1e9) {
  ExportSource s = testing::LandingSource();
  for (const ExportOptions& options : {ExportOptions{}, Ned(Eigen::Vector3d(0.5, -2, 1.25))}) {
    const VehicleFrame frame(options);
    const std::string yaml = PolynomialYaml(s.path, frame, Provenance());
    EXPECT_THAT(yaml, HasSubstr("segments:"));
    EXPECT_THAT(yaml, HasSubstr("time: 10000000000"));
    StatusOr<FlightPath> back = ReadPolynomialYaml(yaml, "plan.yaml");
    ASSERT_TRUE(back.ok()) << back.status().message();
    ASSERT_EQ(back->segments.size(), 1u);
    EXPECT_EQ(back->segments[0].order(), 5);
    double worst = 0;
    for (double t = 0; t <= 10.0; t += 0.01) {
      const TrajectorySample a = s.path.SampleAt(20.0 + t);
      const TrajectorySample b = back->SampleAt(t);
      worst = std::max(worst, (b.position.head<3>() - frame.Position(a.position.head<3>())).norm());
      worst = std::max(worst, std::abs(b.position[kAxisYaw] - frame.Yaw(a.position[kAxisYaw])));
    }
    EXPECT_LT(worst, 1e-9) << options.frame;
  }
}

TEST(SetpointFilesTest, ABadYamlIsRefusedWithWhatIsWrong) {
  EXPECT_THAT(ReadPolynomialYaml("segments: [", "a.yaml").status().message(), HasSubstr("a.yaml: not valid YAML"));
  EXPECT_THAT(ReadPolynomialYaml("other: 1", "a.yaml").status().message(), HasSubstr("segments"));
  EXPECT_THAT(ReadPolynomialYaml("segments:\n  - {N: 2, D: 3, time: 5, coefficients: [[0, 1], [0, 1], [0, 1]]}\n", "a.yaml")
                  .status().message(), HasSubstr("D = 4"));
  EXPECT_THAT(ReadPolynomialYaml("segments:\n  - {N: 2, D: 4, time: 5, coefficients: [[0, 1], [0, 1], [0, 1], [0]]}\n", "a.yaml")
                  .status().message(), HasSubstr("coefficients[3]: expected N numbers"));
  EXPECT_THAT(ReadPolynomialYaml("segments:\n  - {N: 2, D: 4, coefficients: []}\n", "a.yaml").status().message(),
              HasSubstr("needs N, D, time and coefficients"));
}

Mission TestMission(bool amsl = false) {
  const ExportSource s = testing::LandingSource();
  const GeodeticFrame geo(testing::Px4Home());
  return MissionFromPath(s.path, geo, ExportOptions{}, amsl);
}

TEST(MissionFilesTest, TheMissionFollowsThePathAndEndsInALanding) {
  const Mission m = TestMission();
  // About 10.2 m of path at 2 m spacing: the start, four waypoints and the landing.
  ASSERT_EQ(m.items.size(), 6u);
  for (std::size_t i = 0; i + 1 < m.items.size(); ++i) EXPECT_EQ(m.items[i].command, kMavCmdNavWaypoint);
  EXPECT_EQ(m.items.back().command, kMavCmdNavLand);
  const GeodeticFrame geo(testing::Px4Home());
  const Eigen::Vector3d end = geo.ToLocal(m.items.back().latitude_deg, m.items.back().longitude_deg, m.items.back().altitude_m);
  EXPECT_LT((end - testing::LandingSource().path.SampleAt(30).position.head<3>()).norm(), 1e-6);
  EXPECT_NEAR(m.items.back().params[3], 90.0 - 1.0 * 180 / M_PI, 1e-9);  // heading of the final yaw
  EXPECT_NEAR(m.hover_speed_mps, 10.2 / 10.0, 0.02);
  const Mission amsl = TestMission(true);
  EXPECT_EQ(amsl.items[0].frame, kMavFrameGlobal);
  EXPECT_NEAR(amsl.items[0].altitude_m, 488.0 + 5.0, 1e-6);
}

TEST(MissionFilesTest, ThePlanHasQGroundControlsFieldsAndParsesBackToTheSameMission) {
  const Mission m = TestMission();
  const std::vector<Eigen::Vector2d> fence = {{47.3977, 8.5455}, {47.3979, 8.5455}, {47.3979, 8.5458}};
  const std::string text = QgcPlanJson(m, {fence}, Provenance());
  const nlohmann::json doc = nlohmann::json::parse(text);
  EXPECT_EQ(doc["fileType"], "Plan");
  EXPECT_EQ(doc["version"], 1);
  EXPECT_EQ(doc["groundStation"], "Perch test");
  const nlohmann::json& mission = doc["mission"];
  EXPECT_EQ(mission["version"], 2);
  EXPECT_EQ(mission["firmwareType"], kMavAutopilotPx4);
  EXPECT_EQ(mission["vehicleType"], kMavTypeQuadrotor);
  for (const char* key : {"cruiseSpeed", "hoverSpeed"}) EXPECT_TRUE(mission[key].is_number()) << key;
  EXPECT_EQ(mission["plannedHomePosition"], nlohmann::json({47.397742, 8.545594, 488.0}));
  ASSERT_EQ(mission["items"].size(), m.items.size());
  for (const nlohmann::json& item : mission["items"]) {
    EXPECT_EQ(item["type"], "SimpleItem");
    EXPECT_TRUE(item["autoContinue"].get<bool>());
    EXPECT_EQ(item["frame"], kMavFrameGlobalRelativeAlt);
    EXPECT_EQ(item["params"].size(), 7u);
  }
  EXPECT_EQ(mission["items"].back()["command"], kMavCmdNavLand);
  EXPECT_EQ(doc["geoFence"]["version"], 2);
  EXPECT_EQ(doc["geoFence"]["polygons"][0]["polygon"].size(), 3u);
  EXPECT_TRUE(doc["geoFence"]["polygons"][0]["inclusion"].get<bool>());
  EXPECT_EQ(doc["rallyPoints"]["version"], 2);
  EXPECT_EQ(doc["perch"]["overridden_checks"], nlohmann::json({"site"}));
  StatusOr<Mission> back = ReadQgcPlan(text, "landing.plan");
  ASSERT_TRUE(back.ok()) << back.status().message();
  std::string difference;
  EXPECT_TRUE(SameMission(m, *back, &difference)) << difference;
}

TEST(MissionFilesTest, TheWplHasTwelveFieldsAHomeRowAndParsesBackToTheSameMission) {
  for (bool amsl : {false, true}) {
    const Mission m = TestMission(amsl);
    const std::string text = QgcWpl(m);
    std::istringstream in(text);
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "QGC WPL 110");
    std::getline(in, line);
    EXPECT_EQ(line.rfind("0\t1\t0\t16\t", 0), 0u) << line;  // home: index 0, current, global frame
    int rows = 1;
    while (std::getline(in, line)) {
      ++rows;
      EXPECT_EQ(std::count(line.begin(), line.end(), '\t'), 11) << line;
    }
    EXPECT_EQ(rows, 1 + static_cast<int>(m.items.size()));
    StatusOr<Mission> back = ReadQgcWpl(text, "landing.waypoints");
    ASSERT_TRUE(back.ok()) << back.status().message();
    std::string difference;
    EXPECT_TRUE(SameMission(m, *back, &difference)) << difference;
  }
}

TEST(MissionFilesTest, BadMissionFilesAreRefusedWithTheLineOrKey) {
  EXPECT_THAT(ReadQgcWpl("QGC WPL 120\n", "a.txt").status().message(), HasSubstr("line 1: expected \"QGC WPL 110\""));
  EXPECT_THAT(ReadQgcWpl("QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t47\t8\t400\n", "a.txt").status().message(),
              HasSubstr("line 2: expected 12 tab-separated fields, got 11"));
  EXPECT_THAT(ReadQgcWpl("QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t47\t8\tx\t1\n", "a.txt").status().message(),
              HasSubstr("field 11 is not a number"));
  EXPECT_THAT(ReadQgcWpl("QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t47\t8\t400\t1\n", "a.txt").status().message(),
              HasSubstr("no mission items"));
  EXPECT_THAT(ReadQgcWpl("QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t47\t8\t400\t1\n5\t0\t3\t16\t0\t0\t0\t0\t47\t8\t4\t1\n", "a.txt")
                  .status().message(), HasSubstr("index 5, expected 1"));
  EXPECT_THAT(ReadQgcPlan("{", "a.plan").status().message(), HasSubstr("not valid JSON"));
  EXPECT_THAT(ReadQgcPlan(R"({"fileType": "Fence"})", "a.plan").status().message(), HasSubstr("fileType"));
  EXPECT_THAT(ReadQgcPlan(R"({"fileType": "Plan", "version": 1, "mission": {"version": 1}})", "a.plan").status().message(),
              HasSubstr("mission.version: expected 2"));
  EXPECT_THAT(ReadQgcPlan(R"({"fileType": "Plan", "version": 1, "mission": {"version": 2, "plannedHomePosition": [1, 2, 3], "items": []}})",
                          "a.plan").status().message(), HasSubstr("at least one item"));
}

TEST(MissionFilesTest, AGeoJsonFenceIsItsFirstPolygonInLatitudeLongitude) {
  const std::string collection = R"({"type": "FeatureCollection", "features": [
      {"type": "Feature", "geometry": {"type": "Point", "coordinates": [8.5, 47.4]}},
      {"type": "Feature", "geometry": {"type": "Polygon", "coordinates": [[[8.54, 47.39], [8.55, 47.39], [8.55, 47.40], [8.54, 47.39]]]}}]})";
  StatusOr<std::vector<Eigen::Vector2d>> fence = ReadGeoJsonPolygon(collection, "fence.geojson");
  ASSERT_TRUE(fence.ok()) << fence.status().message();
  ASSERT_EQ(fence->size(), 3u);  // the closing vertex dropped
  EXPECT_TRUE((*fence)[0].isApprox(Eigen::Vector2d(47.39, 8.54)));  // GeoJSON's [lon, lat] turned round
  EXPECT_THAT(ReadGeoJsonPolygon("[]", "f.geojson").status().message(), HasSubstr("no Polygon geometry"));
  EXPECT_THAT(ReadGeoJsonPolygon(R"({"type": "Polygon", "coordinates": [[[8, 47], [8.1, 47], [8, 47]]]})", "f.geojson")
                  .status().message(), HasSubstr("at least three"));
  EXPECT_THAT(ReadGeoJsonPolygon(R"({"type": "Polygon", "coordinates": [[[8, 97], [8.1, 47], [8, 47.1]]]})", "f.geojson")
                  .status().message(), HasSubstr("outside latitude"));
  EXPECT_THAT(ReadGeoJsonPolygon("{", "f.geojson").status().message(), HasSubstr("not valid JSON"));
}

TEST(ExporterTest, AnOverrideIsWrittenIntoEveryFormat) {
  ExportSource s = testing::LandingSource();
  s.site = FieldSample{0.2, 100.0};
  for (const char* format : {"csv", "yaml", "plan"}) {
    ExportRequest request;
    request.format = format;
    EXPECT_FALSE(PrepareExport(s, request).ok()) << format;
    request.overrides = {"site"};
    StatusOr<PreparedExport> out = PrepareExport(s, request);
    ASSERT_TRUE(out.ok()) << format << ": " << out.status().message();
    EXPECT_THAT(out->text, HasSubstr("site")) << format;
    EXPECT_THAT(out->text, HasSubstr("overridden")) << format;
  }
  // WPL has no room for the record: an override is refused there.
  ExportRequest wpl;
  wpl.format = "wpl";
  wpl.overrides = {"site"};
  StatusOr<PreparedExport> refused = PrepareExport(s, wpl);
  ASSERT_FALSE(refused.ok());
  EXPECT_THAT(refused.status().message(), HasSubstr("QGC WPL 110 has no room to record the overridden checks (site)"));
}

}  // namespace
}  // namespace perch
