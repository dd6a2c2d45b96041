#include "engine/pipeline/pipeline_options.h"

#include <functional>
#include <vector>

#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include "tests/support/temp_dir.h"

namespace perch {
namespace {

using ::testing::HasSubstr;

TEST(PipelineOptionsTest, DefaultsAreValid) {
  std::string error;
  EXPECT_TRUE(PipelineOptions{}.Check(&error)) << error;
  EXPECT_TRUE(RunOptions{}.Check(&error)) << error;
}

TEST(PipelineOptionsTest, JsonRoundTrip) {
  PipelineOptions a;
  a.run.threads = 3;
  a.run.log_level = "debug";
  PipelineOptions b;
  ASSERT_TRUE(OptionsFromJson(OptionsToJson(a), &b).ok());
  EXPECT_EQ(OptionsToJson(b), OptionsToJson(a));
  EXPECT_EQ(b.run.threads, 3);
  EXPECT_EQ(b.run.log_level, "debug");
}

// The GUI re-plans without running perception again exactly when SamePerception holds.
TEST(PipelineOptionsTest, SamePerceptionIgnoresWhatOnlyPlanningReads) {
  const PipelineOptions base;
  PipelineOptions planning_only = base;
  planning_only.planning.objective = "J1-2";
  planning_only.planning.alpha2 = 4.0;
  planning_only.planning.order = 9;
  planning_only.vehicle.max_horizontal_speed_mps = 1.0;
  planning_only.mission.interest_point_m = Eigen::Vector3d(1, 2, 3);
  planning_only.mission.first_frame = 40;
  planning_only.run.threads = 1;
  planning_only.export_options.frame = "ned";
  EXPECT_TRUE(SamePerception(base, planning_only));
  // What the field, the maps or the exploration accumulator are made with.
  for (const auto& change : std::vector<std::function<void(PipelineOptions*)>>{
           [](PipelineOptions* o) { o->planning.sigma_explore_m = 5.0; },
           [](PipelineOptions* o) { o->vehicle.radius_m = 0.5; },
           [](PipelineOptions* o) { o->field.site_min_support *= 2; },
           [](PipelineOptions* o) { o->mission.ground_level_m = 1.0; },
           [](PipelineOptions* o) { o->stereo.frame_list_length += 10; }}) {
    PipelineOptions perceived = planning_only;
    change(&perceived);
    EXPECT_FALSE(SamePerception(base, perceived));
  }
}

TEST(PipelineOptionsTest, CheckNamesTheSectionAndKey) {
  PipelineOptions o;
  o.run.threads = -1;
  std::string error;
  EXPECT_FALSE(o.Check(&error));
  EXPECT_THAT(error, HasSubstr("run.threads: must be in [0, 256], got -1"));
  o = PipelineOptions{};
  o.run.log_level = "loud";
  EXPECT_FALSE(o.Check(&error));
  EXPECT_THAT(error, HasSubstr("run.log_level: must be one of debug, info"));
}

TEST(PipelineOptionsTest, DefaultsDumpListsEverySection) {
  const std::string json = OptionsToJson(PipelineOptions{});
  EXPECT_THAT(json, HasSubstr("\"run\": {"));
  EXPECT_THAT(json, HasSubstr("\"threads\": 0"));
}

TEST(PipelineOptionsTest, VehicleAndMissionDefaultsAreValidAndRoundTrip) {
  std::string error;
  EXPECT_TRUE(VehicleOptions{}.Check(&error)) << error;
  EXPECT_TRUE(MissionOptions{}.Check(&error)) << error;
  PipelineOptions a;
  a.vehicle.radius_m = 0.35;
  a.vehicle.max_yaw_rate_dps = 45;
  a.mission.interest_point_m = Eigen::Vector3d(3, 2, 3.5);
  a.mission.ground_cutoff_m = 1.0;
  a.mission.first_frame = 30;
  PipelineOptions b;
  ASSERT_TRUE(OptionsFromJson(OptionsToJson(a), &b).ok());
  EXPECT_EQ(OptionsToJson(b), OptionsToJson(a));
  EXPECT_EQ(*b.mission.interest_point_m, Eigen::Vector3d(3, 2, 3.5));
  const std::string json = OptionsToJson(PipelineOptions{});
  EXPECT_THAT(json, HasSubstr("\"vehicle\": {"));
  EXPECT_THAT(json, HasSubstr("\"mission\": {"));
  EXPECT_THAT(json, HasSubstr("\"interest_point_m\": null"));
  PipelineOptions bad;
  bad.mission.ground_cutoff_m = -1;
  EXPECT_FALSE(bad.Check(&error));
  EXPECT_THAT(error, HasSubstr("mission.ground_cutoff_m: must be in [0, 1000]"));
}

// The one precedence rule: built-in defaults < the session's suggestions < an options file (the
// keys it holds) < the command line (tested with perch replay).
TEST(PipelineOptionsTest, TheSessionOverridesTheDefaultsAndAFileOverridesTheSession) {
  Session session;
  VehicleOptions vehicle;
  vehicle.radius_m = 0.35;
  session.vehicle = vehicle;
  session.mission.interest_point_m = Eigen::Vector3d(3, 2, 3.5);
  session.mission.ground_cutoff_m = 1.0;
  PipelineOptions options = OptionsForSession(session);
  EXPECT_EQ(options.vehicle.radius_m, 0.35);
  EXPECT_EQ(options.mission.ground_cutoff_m, 1.0);
  EXPECT_EQ(*options.mission.interest_point_m, Eigen::Vector3d(3, 2, 3.5));
  EXPECT_EQ(options.mission.ground_level_m, MissionOptions{}.ground_level_m);  // not suggested: the default
  EXPECT_EQ(options.stereo.frame_list_length, StereoOptions{}.frame_list_length);
  // A partial file: its keys win, the others keep the session's.
  ASSERT_TRUE(OptionsFromJson(R"({"mission": {"ground_cutoff_m": 0.5, "interest_point_m": null}})", &options).ok());
  EXPECT_EQ(options.mission.ground_cutoff_m, 0.5);
  EXPECT_FALSE(options.mission.interest_point_m.has_value());
  EXPECT_EQ(options.vehicle.radius_m, 0.35);
  // A session without a vehicle leaves the default one.
  EXPECT_EQ(OptionsForSession(Session{}).vehicle.radius_m, VehicleOptions{}.radius_m);
}

// An older build's options file: the keys that moved are refused (unknown keys are errors) with
// where they live now.
TEST(PipelineOptionsTest, AnOlderFilesMovedKeysAreNamedWithTheirNewHome) {
  testing::TempDir dir;
  const std::string file = dir.Write("old.json", R"({"landing": {"vehicle_radius_m": 0.35}, "stereo": {"ground_level_m": 0}})");
  PipelineOptions options;
  const Status s = ReadPipelineOptionsFile(file, &options);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("landing.vehicle_radius_m: unknown key"));
  EXPECT_THAT(s.message(), HasSubstr(file + ": landing.vehicle_radius_m is vehicle.radius_m"));
  EXPECT_THAT(s.message(), HasSubstr("stereo.ground_level_m is mission.ground_level_m"));
  EXPECT_EQ(options.vehicle.radius_m, VehicleOptions{}.radius_m);  // untouched
}

}  // namespace
}  // namespace perch
