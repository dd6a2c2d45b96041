// The export's feasibility checks, one rejection class at a time: each fails on the trajectory
// that breaks it, names the sample, the limit and a fix, refuses the export, and can be let
// through only by its own override (finite and time never).
#include <cmath>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/vehicle/export_checks.h"
#include "engine/vehicle/exporter.h"
#include "engine/vehicle/vehicle_frame.h"
#include "tests/engine/vehicle/vehicle_fixture.h"

namespace perch {
namespace {

using ::testing::HasSubstr;

const CheckResult& Check(const ExportReview& r, const std::string& name) {
  for (const CheckResult& c : r.checks) {
    if (c.name == name) return c;
  }
  static CheckResult none;
  ADD_FAILURE() << "no check " << name;
  return none;
}

// Only `name` fails, with every piece of `expected` in its message; the export (with the limits
// the source's options and the request make) is refused with the reason, and only this check's
// override lets it through.
void ExpectOnlyFailure(const ExportSource& source, const std::string& name, const std::vector<std::string>& expected,
                       ExportRequest request = {}) {
  StatusOr<ExportLimits> limits = LimitsFor(source, request);
  ASSERT_TRUE(limits.ok()) << limits.status().message();
  const ExportReview r = ReviewExport(source, *limits, {});
  EXPECT_FALSE(r.ok()) << name;
  for (const CheckResult& c : r.checks) {
    EXPECT_EQ(c.passed, c.name != name) << c.name << ": " << c.failure;
  }
  for (const std::string& piece : expected) EXPECT_THAT(Check(r, name).failure, HasSubstr(piece)) << name;
  StatusOr<PreparedExport> refused = PrepareExport(source, request);
  EXPECT_FALSE(refused.ok());
  EXPECT_THAT(refused.status().message(), HasSubstr(name + ":"));
  request.overrides = {name};
  StatusOr<PreparedExport> let_through = PrepareExport(source, request);
  ASSERT_TRUE(let_through.ok()) << name << ": " << let_through.status().message();
  EXPECT_EQ(let_through->review.overrides(), std::vector<std::string>{name});
  request.overrides = {name == "site" ? "start" : "site"};
  EXPECT_FALSE(PrepareExport(source, request).ok()) << name;
}

TEST(ExportChecksTest, AGoodLandingPassesEveryCheck) {
  const ExportSource s = testing::LandingSource();
  const ExportReview r = ReviewExport(s, ExportLimitsFor(s.options), {});
  EXPECT_TRUE(r.ok()) << r.Reason();
  EXPECT_EQ(r.checks.size(), ExportCheckNames().size());
  EXPECT_EQ(r.samples, 501);  // 10 s every 20 ms, and the end
}

TEST(ExportChecksTest, EachVehicleLimitIsCheckedAlongTheSampledPath) {
  const ExportSource s = testing::LandingSource();
  struct Case {
    const char* check;
    std::function<void(VehicleOptions*)> tighten;
    std::vector<std::string> expected;
  };
  const std::vector<Case> cases = {
      {"speed", [](VehicleOptions* v) { v->max_horizontal_speed_mps = 1.0; }, {"horizontal speed", "limit 1.00 m/s", "--max-speed"}},
      {"speed", [](VehicleOptions* v) { v->max_vertical_speed_mps = 0.2; }, {"vertical speed", "--max-vertical-speed"}},
      {"acceleration", [](VehicleOptions* v) { v->max_acceleration_mps2 = 0.3; }, {"acceleration", "--max-acceleration"}},
      {"jerk", [](VehicleOptions* v) { v->max_jerk_mps3 = 0.3; }, {"jerk", "--max-jerk"}},
      {"yaw_rate", [](VehicleOptions* v) { v->max_yaw_rate_dps = 5; }, {"yaw rate", "--max-yaw-rate"}},
  };
  for (const Case& c : cases) {
    ExportLimits limits = ExportLimitsFor(s.options);
    c.tighten(&limits.vehicle);
    const ExportReview r = ReviewExport(s, limits, {});
    const CheckResult& result = Check(r, c.check);
    EXPECT_FALSE(result.passed) << c.check;
    EXPECT_THAT(result.failure, HasSubstr("sample ")) << c.check;
    for (const std::string& piece : c.expected) EXPECT_THAT(result.failure, HasSubstr(piece)) << c.check;
    // The quintic peaks mid-way: the first failing sample is inside, not at a waypoint or end.
    EXPECT_GT(result.failures, 1) << c.check;
  }
}

// Each failing sample's time is kept (the GUI marks them on the trajectory): exactly the samples
// beyond the limit.
TEST(ExportChecksTest, TheFailingSamplesAreWhereThePathBreaksTheLimit) {
  const ExportSource s = testing::LandingSource();
  ExportLimits limits = ExportLimitsFor(s.options);
  limits.vehicle.max_horizontal_speed_mps = 1.5;
  const ExportReview r = ReviewExport(s, limits, {});
  const CheckResult& speed = Check(r, "speed");
  ASSERT_EQ(static_cast<int>(speed.failed_at_s.size()), speed.failures);
  std::size_t beyond = 0;
  for (const TrajectorySample& sample : s.path.Sample(r.dt_s)) beyond += sample.velocity.head<2>().norm() > 1.5;
  EXPECT_EQ(speed.failed_at_s.size(), beyond);
  for (double t : speed.failed_at_s) EXPECT_GT(s.path.SampleAt(t).velocity.head<2>().norm(), 1.5) << t;
  EXPECT_TRUE(Check(r, "jerk").failed_at_s.empty());
}

TEST(ExportChecksTest, ASpeedTheVehicleAlreadyHasIsItsLimitAtTheStart) {
  ExportSource s = testing::LandingSource();
  ExportLimits limits = ExportLimitsFor(s.options);
  limits.vehicle.max_horizontal_speed_mps = 1.5;  // the path peaks at 1.875 m/s
  EXPECT_FALSE(Check(ReviewExport(s, limits, {}), "speed").passed);
  s.start.rate.x() = 2.0;  // the vehicle is already faster than the path ever is
  EXPECT_TRUE(Check(ReviewExport(s, limits, {}), "speed").passed);
}

TEST(ExportChecksTest, AltitudeBoundsHoldBetweenWaypoints) {
  ExportSource s = testing::LandingSource();
  s.options.export_options.min_altitude_m = 3.5;  // the path ends at 3.x m: only its last stretch is below
  ExpectOnlyFailure(s, "altitude", {"altitude", "outside [3.50, 120.00] m", "--min-altitude"});
}

TEST(ExportChecksTest, AGeofenceBoxOrPolygonHoldsAlongThePath) {
  ExportSource s = testing::LandingSource();
  s.options.export_options.geofence_min_m = Eigen::Vector3d(-1, -1, 0);
  s.options.export_options.geofence_max_m = Eigen::Vector3d(9, 5, 10);  // the path ends at y = 6
  ExpectOnlyFailure(s, "geofence", {"outside the geofence box"});
  s = testing::LandingSource();
  // A polygon (from a GeoJSON file: latitude, longitude) that holds the touchdown but not the
  // straight path's first half.
  ExportRequest request;
  const GeodeticFrame geo(testing::Px4Home());
  for (const Eigen::Vector2d& v : std::vector<Eigen::Vector2d>{{-1, -1}, {10, -1}, {10, 8}, {7.5, 8}, {4, 1}}) {
    const Geodetic g = geo.ToGeodetic(Eigen::Vector3d(v.x(), v.y(), 0));
    request.fence_latlon.emplace_back(g.latitude_deg, g.longitude_deg);
  }
  ExpectOnlyFailure(s, "geofence", {"outside the geofence polygon"}, request);
  EXPECT_TRUE(InsidePolygon({{0, 0}, {2, 0}, {2, 2}, {0, 2}}, {1, 1}));
  EXPECT_FALSE(InsidePolygon({{0, 0}, {2, 0}, {2, 2}, {0, 2}}, {3, 1}));
}

TEST(ExportChecksTest, TheVehicleMustBeAtRestAtTouchdown) {
  ExportSource s = testing::LandingSource();
  // Cut the flight short mid-way: it ends moving.
  s.path.until_s.back() = 25.0;
  ExpectOnlyFailure(s, "final_state", {"not be at rest at touchdown", "velocity"});
}

TEST(ExportChecksTest, TheSiteMustBeConfidentInTheField) {
  ExportSource s = testing::LandingSource();
  s.site = FieldSample{0.3, 100.0};
  ExpectOnlyFailure(s, "site", {"field confidence 0.300", "field.site_min_confidence"});
  s.site = FieldSample{0.9, 1.0};  // confident, but on almost no evidence
  ExpectOnlyFailure(s, "site", {"support 1.0"});
  s.site.reset();
  s.site_source = "perch fly keeps no field";
  ExpectOnlyFailure(s, "site", {"its confidence is unknown (perch fly keeps no field)"});
}

TEST(ExportChecksTest, TheStartMustBeWhereTheVehicleIs) {
  ExportSource s = testing::LandingSource();
  s.start.value.x() += 0.5;
  ExpectOnlyFailure(s, "start", {"starts 0.500 m", "export.start_tolerance_m", "perch plan"});
  s = testing::LandingSource();
  s.start.rate.y() = 1.0;
  ExpectOnlyFailure(s, "start", {"1.000 m/s"});
  s = testing::LandingSource();
  s.start_t = 19.0;  // an old plan: the vehicle has moved on since
  ExpectOnlyFailure(s, "start", {"session time 19.00 s"});
}

TEST(ExportChecksTest, SegmentsMustHandOverContinuously) {
  ExportSource s = testing::LandingSource();
  // A re-plan at t = 22.5 s that starts from the right place and velocity but another acceleration
  // (none, where the first still accelerates at 0.56 m/s^2).
  const PolynomialTrajectory& first = s.path.segments[0];
  const TrajectorySample at = first.SampleAt(22.5);
  std::array<Eigen::VectorXd, kFlatAxes> c;
  for (int a = 0; a < kFlatAxes; ++a) c[a] = testing::RestToRest(0, at.position, first.Evaluate(30, 0), 7.5).coefficients(a);
  for (int a = 0; a < kFlatAxes; ++a) c[a][1] = at.velocity[a];
  s.path.until_s[0] = 22.5;
  s.path.segments.emplace_back(22.5, 7.5, c);
  s.path.until_s.push_back(30.0);
  const ExportReview r = ReviewExport(s, ExportLimitsFor(s.options), {});
  EXPECT_FALSE(Check(r, "continuity").passed);
  EXPECT_THAT(Check(r, "continuity").failure, HasSubstr("hand-over 0 -> 1 (t = 2.50 s)"));
  EXPECT_THAT(Check(r, "continuity").failure, HasSubstr("acceleration is not continuous"));
}

TEST(ExportChecksTest, ANonFiniteOrBackwardsPathIsNeverLetThrough) {
  ExportSource s = testing::LandingSource();
  std::array<Eigen::VectorXd, kFlatAxes> c;
  for (int a = 0; a < kFlatAxes; ++a) c[a] = s.path.segments[0].coefficients(a);
  c[kAxisZ][2] = std::numeric_limits<double>::quiet_NaN();
  s.path.segments[0] = PolynomialTrajectory(20.0, 10.0, c);
  ExportReview r = ReviewExport(s, ExportLimitsFor(s.options), ExportCheckNames());
  EXPECT_FALSE(r.ok());
  EXPECT_THAT(Check(r, "finite").failure, HasSubstr("coefficient z[2] is not a finite number"));
  EXPECT_FALSE(Check(r, "finite").overridden);
  EXPECT_THAT(Check(r, "speed").failure, HasSubstr("not checked"));

  s = testing::LandingSource();
  s.path.until_s[0] = 19.0;  // flown until before it began
  r = ReviewExport(s, ExportLimitsFor(s.options), ExportCheckNames());
  EXPECT_FALSE(r.ok());
  EXPECT_THAT(Check(r, "time").failure, HasSubstr("time must increase"));
}

TEST(ExportChecksTest, AnUnknownOverrideOrFormatIsRefusedByName) {
  const ExportSource s = testing::LandingSource();
  ExportRequest request;
  request.overrides = {"limits"};
  StatusOr<PreparedExport> out = PrepareExport(s, request);
  ASSERT_FALSE(out.ok());
  EXPECT_THAT(out.status().message(), HasSubstr("--override limits: no such check"));
  request = ExportRequest{};
  request.format = "kml";
  EXPECT_THAT(PrepareExport(s, request).status().message(), HasSubstr("format kml"));
}

TEST(ExportChecksTest, GeodeticFormatsNeedAnOrigin) {
  ExportSource s = testing::LandingSource();
  s.geodetic_origin.reset();
  for (const char* format : {"plan", "wpl"}) {
    ExportRequest request;
    request.format = format;
    StatusOr<PreparedExport> out = PrepareExport(s, request);
    ASSERT_FALSE(out.ok()) << format;
    EXPECT_THAT(out.status().message(), HasSubstr("no geodetic_origin: give one with --origin"));
    request.origin = testing::Px4Home();
    EXPECT_TRUE(PrepareExport(s, request).ok()) << format;
  }
  ExportRequest csv;
  EXPECT_TRUE(PrepareExport(s, csv).ok());  // local setpoints need none
}

TEST(ExportOptionsTest, BadBoundsAreRefusedWithTheKey) {
  std::string error;
  ExportOptions o;
  EXPECT_TRUE(o.Check(&error)) << error;
  o.min_altitude_m = 50;
  o.max_altitude_m = 40;
  EXPECT_FALSE(o.Check(&error));
  EXPECT_THAT(error, HasSubstr("min_altitude_m: must be below max_altitude_m"));
  o = ExportOptions{};
  o.geofence_min_m = Eigen::Vector3d(0, 0, 0);
  EXPECT_FALSE(o.Check(&error));
  EXPECT_THAT(error, HasSubstr("give both corners"));
  o.geofence_max_m = Eigen::Vector3d(10, -1, 5);
  EXPECT_FALSE(o.Check(&error));
  EXPECT_THAT(error, HasSubstr("every coordinate must be above"));
  o = ExportOptions{};
  o.frame = "nwu";
  EXPECT_FALSE(o.Check(&error));
  EXPECT_THAT(error, HasSubstr("frame"));
  o = ExportOptions{};
  o.setpoint_rate_hz = 1;  // below PX4's offboard minimum
  EXPECT_FALSE(o.Check(&error));
  EXPECT_THAT(error, HasSubstr("setpoint_rate_hz"));
}

}  // namespace
}  // namespace perch
