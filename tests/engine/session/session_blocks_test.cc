// The session's vehicle and mission blocks (schema_version 2): written and read back exactly,
// every key checked as the options check it, and a schema 1 session still loads with its
// interest point as the mission's suggestion.
#include "engine/session/session.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>

#include "engine/session/image_io.h"
#include "tests/support/temp_dir.h"

namespace perch {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using Json = nlohmann::ordered_json;

class SessionBlocksTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = dir_.File("session");
    fs::create_directories(folder_ + "/images");
    Session s;
    s.camera = CameraModel::Pinhole(32, 24, 30, 30, 15.5, 11.5);
    Frame f;
    f.id = "0";
    f.image = "images/0.png";
    s.frames.push_back(f);
    ASSERT_TRUE(WritePng(folder_ + "/" + f.image, cv::Mat(24, 32, CV_8UC1, cv::Scalar(90))).ok());
    session_ = s;
  }
  std::optional<Session> WriteAndLoad(const Session& s, ValidationReport* report) {
    EXPECT_TRUE(WriteSessionJson(s, folder_).ok());
    return LoadSession(folder_, report);
  }
  void EditJson(const std::function<void(Json&)>& edit) {
    Json j = Json::parse(testing::ReadAll(folder_ + "/session.json"));
    edit(j);
    std::ofstream(folder_ + "/session.json") << j.dump(1);
  }
  std::string Rejection() {
    ValidationReport report;
    EXPECT_FALSE(LoadSession(folder_, &report).has_value());
    std::string all;
    for (const Problem& p : report.problems) all += p.ToString() + "\n";
    return all;
  }

  testing::TempDir dir_;
  std::string folder_;
  Session session_;
};

TEST_F(SessionBlocksTest, AVehicleAndMissionSuggestionsRoundTrip) {
  Session s = session_;
  VehicleOptions vehicle;
  vehicle.radius_m = 0.35;
  vehicle.max_jerk_mps3 = 7.5;
  s.vehicle = vehicle;
  s.mission.interest_point_m = Eigen::Vector3d(3, 2, 3.5);
  s.mission.ground_cutoff_m = 1.0;
  ValidationReport report;
  const std::optional<Session> loaded = WriteAndLoad(s, &report);
  ASSERT_TRUE(loaded.has_value()) << report.ToStatus().message();
  EXPECT_EQ(loaded->schema_version, kSessionSchemaVersion);
  ASSERT_TRUE(loaded->vehicle.has_value());
  EXPECT_EQ(OptionsToJson(*loaded->vehicle), OptionsToJson(vehicle));
  EXPECT_EQ(*loaded->mission.interest_point_m, Eigen::Vector3d(3, 2, 3.5));
  EXPECT_EQ(*loaded->mission.ground_cutoff_m, 1.0);
  EXPECT_FALSE(loaded->mission.ground_level_m.has_value());  // not suggested: not written
  EXPECT_FALSE(loaded->mission.depth_accuracy_m.has_value());
  const Json j = Json::parse(testing::ReadAll(folder_ + "/session.json"));
  EXPECT_FALSE(j["mission"].contains("ground_level_m"));
  EXPECT_FALSE(j.contains("suggested_interest_point_m"));
}

TEST_F(SessionBlocksTest, WithoutThemNothingIsSuggested) {
  ValidationReport report;
  const std::optional<Session> loaded = WriteAndLoad(session_, &report);
  ASSERT_TRUE(loaded.has_value());
  EXPECT_FALSE(loaded->vehicle.has_value());
  EXPECT_TRUE(loaded->mission.empty());
  const Json j = Json::parse(testing::ReadAll(folder_ + "/session.json"));
  EXPECT_FALSE(j.contains("vehicle"));
  EXPECT_FALSE(j.contains("mission"));
}

// A vehicle block may give only some keys (the others keep the defaults), as an options file may.
TEST_F(SessionBlocksTest, APartialVehicleKeepsTheDefaultsOfTheRest) {
  ASSERT_TRUE(WriteSessionJson(session_, folder_).ok());
  EditJson([](Json& j) { j["vehicle"] = {{"radius_m", 0.5}}; });
  ValidationReport report;
  const std::optional<Session> loaded = LoadSession(folder_, &report);
  ASSERT_TRUE(loaded && loaded->vehicle);
  EXPECT_EQ(loaded->vehicle->radius_m, 0.5);
  EXPECT_EQ(loaded->vehicle->max_horizontal_speed_mps, VehicleOptions{}.max_horizontal_speed_mps);
}

TEST_F(SessionBlocksTest, ASchemaOneSessionStillLoads) {
  ASSERT_TRUE(WriteSessionJson(session_, folder_).ok());
  EditJson([](Json& j) {
    j["schema_version"] = 1;
    j["suggested_interest_point_m"] = {1.0, 2.0, 3.0};
  });
  ValidationReport report;
  const std::optional<Session> loaded = LoadSession(folder_, &report);
  ASSERT_TRUE(loaded.has_value()) << report.ToStatus().message();
  EXPECT_EQ(loaded->schema_version, 1);
  EXPECT_FALSE(loaded->vehicle.has_value());
  EXPECT_EQ(*loaded->mission.interest_point_m, Eigen::Vector3d(1, 2, 3));
}

TEST_F(SessionBlocksTest, EveryProblemInTheBlocksIsNamed) {
  ASSERT_TRUE(WriteSessionJson(session_, folder_).ok());
  struct Case {
    std::function<void(Json&)> edit;
    const char* expected;
  };
  const Case cases[] = {
      {[](Json& j) { j["vehicle"] = 3; }, "session.json: vehicle: expected an object"},
      {[](Json& j) { j["vehicle"] = {{"radius", 0.3}}; }, "session.json: vehicle.radius: unknown key (known here:"},
      {[](Json& j) { j["vehicle"] = {{"radius_m", "big"}}; }, "vehicle.radius_m: expected a number, got a string"},
      {[](Json& j) { j["vehicle"] = {{"radius_m", -1}}; }, "vehicle.radius_m: must be in [0.01, 100], got -1"},
      {[](Json& j) { j["mission"] = {{"ground_cutoff_m", -2}}; }, "mission.ground_cutoff_m: must be in [0, 1000], got -2"},
      {[](Json& j) { j["mission"] = {{"interest_point_m", {1, 2}}}; }, "mission.interest_point_m: expected three numbers"},
      {[](Json& j) { j["mission"] = {{"first_frame", 3}}; }, "mission.first_frame: where a run starts is the run's choice"},
      {[](Json& j) { j["suggested_interest_point_m"] = {1, 2, 3}; }, "schema_version 2 keeps it as mission.interest_point_m"},
  };
  const std::string good = testing::ReadAll(folder_ + "/session.json");
  for (const Case& c : cases) {
    std::ofstream(folder_ + "/session.json") << good;
    EditJson(c.edit);
    EXPECT_THAT(Rejection(), HasSubstr(c.expected));
  }
}

}  // namespace
}  // namespace perch
