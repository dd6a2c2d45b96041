#include "engine/sim/simulator.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "engine/session/session.h"
#include "tests/support/temp_dir.h"

namespace perch::sim {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

Scenario Load(const std::string& name) {
  std::string path;
  EXPECT_TRUE(FindScenarioFile(name, {PERCH_SCENARIO_DIR}, &path).ok());
  Scenario scenario;
  const Status s = LoadScenario(path, &scenario);
  EXPECT_TRUE(s.ok()) << s.message();
  return scenario;
}

SimulateOptions Short(int frames) {
  SimulateOptions o;
  o.frames = frames;
  return o;
}

TEST(SimulatorTest, EveryScenarioSimulatesIntoAValidSessionWithGroundTruth) {
  testing::TempDir dir;
  for (const std::string& name : ListScenarios({PERCH_SCENARIO_DIR})) {
    const Scenario scenario = Load(name);
    const std::string out = dir.File(name);
    ASSERT_TRUE(SimulateSession(scenario, Short(3), out, false, nullptr, CancelToken()).ok()) << name;
    ValidationReport report;
    LoadOptions options;
    options.decode_images = true;
    std::optional<Session> session = LoadSession(out, &report, options);
    ASSERT_TRUE(session.has_value()) << name << ": " << report.problems.at(0).ToString();
    EXPECT_EQ(session->frames.size(), 3u);
    ASSERT_TRUE(session->ground_truth.has_value()) << name;
    EXPECT_EQ(session->ground_truth->frames.size(), 3u);
    EXPECT_TRUE(session->mission.interest_point_m.has_value());
    EXPECT_NEAR(session->camera.fx, 315.5, 0.05) << "the paper's camera";
    EXPECT_TRUE(fs::is_regular_file(out + "/" + session->ground_truth->scene)) << "scene stored";
  }
  EXPECT_THAT(ListScenarios({PERCH_SCENARIO_DIR}), ::testing::IsSupersetOf({"box", "building", "rooftop"}));
}

TEST(SimulatorTest, BitIdenticalForASeed) {
  testing::TempDir dir;
  const Scenario box = Load("box");
  SimulateOptions o = Short(2);
  o.seed = 5;
  ASSERT_TRUE(SimulateSession(box, o, dir.File("a"), false, nullptr, CancelToken()).ok());
  ASSERT_TRUE(SimulateSession(box, o, dir.File("b"), false, nullptr, CancelToken()).ok());
  o.seed = 6;
  ASSERT_TRUE(SimulateSession(box, o, dir.File("c"), false, nullptr, CancelToken()).ok());
  for (const char* file : {"session.json", "images/000001.png", "ground_truth/depth/000001.pfm"}) {
    EXPECT_EQ(testing::ReadAll(dir.File(std::string("a/") + file)),
              testing::ReadAll(dir.File(std::string("b/") + file))) << file;
  }
  EXPECT_NE(testing::ReadAll(dir.File("a/images/000001.png")), testing::ReadAll(dir.File("c/images/000001.png")));
  EXPECT_NE(testing::ReadAll(dir.File("a/session.json")), testing::ReadAll(dir.File("c/session.json")));
}

TEST(SimulatorTest, SafeMaskAgreesWithTheBoxGeometry) {
  // The box's safe zone is its top (27 cm) less the 13 cm vehicle radius: |x|, |y| <= 0.155 m.
  const Scenario box = Load("box");
  const CameraModel camera = CameraModel::FromHorizontalFov(box.width, box.height, box.hfov_deg);
  const Renderer renderer(box.scene, camera, RenderOptions{});
  const SafeMap safe_map(box.scene, box.vehicle.radius_m, box.ground_cutoff_m, box.planarity_tolerance_m);
  int safe_pixels = 0, checked_inside = 0;
  const double duration = (box.frames - 1) / box.rate_hz;
  for (double t : {0.4 * duration, 0.5 * duration, 0.6 * duration}) {  // the box below the camera
    const Pose pose = TrueCameraPose(box, 1.47, t);
    cv::Mat image, depth, safe;
    renderer.Render(pose, 1, &image, &depth, &safe_map, &safe);
    for (int v = 0; v < depth.rows; ++v) {
      for (int u = 0; u < depth.cols; ++u) {
        const double z = depth.at<float>(v, u);
        if (z <= 0) continue;
        Eigen::Vector3d ray = camera.Unproject(Eigen::Vector2d(u, v));
        const Eigen::Vector3d world = pose * (ray * (z / ray.z()));
        const bool is_safe = safe.at<uint8_t>(v, u) == 255;
        const double reach = std::max(std::fabs(world.x()), std::fabs(world.y()));
        if (is_safe) {
          ++safe_pixels;
          EXPECT_NEAR(world.z(), 0.27, 2e-3);
          EXPECT_LE(reach, 0.155 + 0.02) << "safe pixel outside the safe zone at " << world.transpose();
        } else if (reach < 0.155 - 0.03 && std::fabs(world.z() - 0.27) < 1e-3) {
          ADD_FAILURE() << "unsafe pixel well inside the safe zone at " << world.transpose();
        }
        checked_inside += reach < 0.155 - 0.03 && std::fabs(world.z() - 0.27) < 1e-3;
      }
    }
  }
  EXPECT_GT(safe_pixels, 1000);
  EXPECT_GT(checked_inside, 1000);
}

TEST(SimulatorTest, SessionPosesCarryEstimatorLikeErrors) {
  testing::TempDir dir;
  SimulateOptions o = Short(200);
  o.noise_correlation_s = 0.1;  // many independent samples in a short flight
  Scenario small = Load("box");
  small.width = 64;  // the poses are under test, not the pictures
  small.height = 40;
  ASSERT_TRUE(SimulateSession(small, o, dir.File("s"), false, nullptr, CancelToken()).ok());
  ValidationReport report;
  const std::optional<Session> s = LoadSession(dir.File("s"), &report, LoadOptions{false, false});
  ASSERT_TRUE(s.has_value());
  double position2 = 0, angle2 = 0;
  for (std::size_t i = 0; i < s->frames.size(); ++i) {
    const Pose& noisy = s->frames[i].world_from_camera;
    const Pose& truth = s->ground_truth->frames[i].world_from_camera;
    position2 += (noisy.translation - truth.translation).squaredNorm() / 3;
    angle2 += std::pow(RotationAngleDeg(noisy.rotation, truth.rotation), 2) / 3;
  }
  const double position_sigma = std::sqrt(position2 / s->frames.size());
  const double angle_sigma = std::sqrt(angle2 / s->frames.size());
  EXPECT_NEAR(position_sigma, 0.02, 0.008);
  EXPECT_NEAR(angle_sigma, 0.5, 0.2);
}

TEST(SimulatorTest, ScenarioTexturesAreRichEnoughForStereo) {
  // SAD block matching needs local contrast: the 5x5 standard deviation of the surfaces the box
  // and building flights see must clearly exceed the sensor noise (1 grey level). The building
  // keeps deliberately uniform surfaces (skylight glass, metal units, car paint), as real roofs do.
  for (const auto& [name, altitude, share] : {std::tuple<std::string, double, double>{"box", 2.19, 0.95},
                                              {"building", 6.51, 0.85}}) {
    const Scenario sc = Load(name);
    const CameraModel camera = CameraModel::FromHorizontalFov(sc.width, sc.height, sc.hfov_deg);
    RenderOptions options;
    options.noise_sigma_dn = 0;
    cv::Mat image;
    // A third of the way: the box flight sees the box, the building flight its west roof edge.
    Renderer(sc.scene, camera, options).Render(TrueCameraPose(sc, altitude, 0.33 * sc.frames / sc.rate_hz), 1, &image, nullptr);
    int textured = 0, total = 0;
    for (int y = 2; y < image.rows - 2; y += 5) {
      for (int x = 2; x < image.cols - 2; x += 5) {
        cv::Scalar mean, sigma;
        cv::meanStdDev(image(cv::Rect(x - 2, y - 2, 5, 5)), mean, sigma);
        textured += sigma[0] > 2.0;
        ++total;
      }
    }
    EXPECT_GT(static_cast<double>(textured) / total, share) << name;
  }
}

TEST(SimulatorTest, AnExistingSessionIsNotOverwrittenWithoutForce) {
  testing::TempDir dir;
  const std::string out = dir.File("s");
  fs::create_directories(out);
  dir.Write("s/keep.txt", "analyst notes");
  const Status s = SimulateSession(Load("box"), Short(1), out, false, nullptr, CancelToken());
  EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(s.message(), HasSubstr("exists already"));
  EXPECT_EQ(testing::ReadAll(out + "/keep.txt"), "analyst notes");
  ASSERT_TRUE(SimulateSession(Load("box"), Short(1), out, true, nullptr, CancelToken()).ok());
  EXPECT_FALSE(fs::exists(out + "/keep.txt"));
  EXPECT_TRUE(fs::exists(out + "/session.json"));
}

TEST(SimulatorTest, ACancelledRunLeavesNothingBehind) {
  testing::TempDir dir;
  CancelToken cancel;
  cancel.Cancel();
  const Status s = SimulateSession(Load("box"), Short(5), dir.File("s"), false, nullptr, cancel);
  EXPECT_EQ(s.code(), StatusCode::kCancelled);
  EXPECT_TRUE(fs::is_empty(dir.path()));  // neither the session nor its staging folder
}

TEST(SimulatorTest, BadOptionsAndScenariosAreRefused) {
  SimulateOptions o;
  o.distortion = "radtan:1,2";
  std::string error;
  EXPECT_FALSE(o.Check(&error));
  EXPECT_THAT(error, HasSubstr("distortion"));
  testing::TempDir dir;
  Scenario scenario;
  Status s = LoadScenario(dir.Write("bad.json", R"({"name": "x", "camera": {}})"), &scenario);
  EXPECT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("camera.width: missing"));
  std::string path;
  EXPECT_THAT(FindScenarioFile("nope", {PERCH_SCENARIO_DIR}, &path).message(), HasSubstr("known: box"));
}

// A simulated session knows its vehicle and suggests its scenario's mission, so that a run with
// the session's options is judged for the vehicle and the rooftop the truth was made for.
TEST(SimulatorTest, SessionsRecordTheScenariosVehicleAndSuggestItsCutoff) {
  testing::TempDir dir;
  const Scenario building = Load("building");
  EXPECT_EQ(building.vehicle.radius_m, 0.35);
  ASSERT_TRUE(SimulateSession(building, Short(2), dir.File("b"), false, nullptr, CancelToken()).ok());
  ValidationReport report;
  const std::optional<Session> session = LoadSession(dir.File("b"), &report);
  ASSERT_TRUE(session.has_value());
  ASSERT_TRUE(session->vehicle.has_value());
  EXPECT_EQ(session->vehicle->radius_m, building.vehicle.radius_m);
  EXPECT_EQ(session->ground_truth->vehicle_radius_m, building.vehicle.radius_m);  // the truth's, the same
  EXPECT_EQ(*session->mission.ground_cutoff_m, building.ground_cutoff_m);
  EXPECT_EQ(*session->mission.ground_level_m, building.scene.ground_z);
  EXPECT_EQ(*session->mission.interest_point_m, building.suggested_interest_point_m);
  EXPECT_FALSE(session->mission.depth_accuracy_m.has_value());
}

// Scenario files older than the vehicle block gave the radius as safe_mask.vehicle_radius_m (the
// scenario stored with an older simulated session is one): still read; both at once is refused.
TEST(SimulatorTest, TheVehicleRadiusOfAnOlderScenarioFileIsRead) {
  testing::TempDir dir;
  std::string path;
  ASSERT_TRUE(FindScenarioFile("box", {PERCH_SCENARIO_DIR}, &path).ok());
  std::string text = testing::ReadAll(path);
  const std::string block = "\"vehicle\": {\"radius_m\": 0.13},";
  const auto at = text.find(block);
  ASSERT_NE(at, std::string::npos);
  std::string old = text;
  old.erase(at, block.size());
  old.replace(old.find("\"safe_mask\": {"), 14, "\"safe_mask\": {\"vehicle_radius_m\": 0.2, ");
  Scenario scenario;
  Status s = LoadScenario(dir.Write("old.json", old), &scenario);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(scenario.vehicle.radius_m, 0.2);
  std::string both = text;
  both.replace(both.find("\"safe_mask\": {"), 14, "\"safe_mask\": {\"vehicle_radius_m\": 0.2, ");
  s = LoadScenario(dir.Write("both.json", both), &scenario);
  EXPECT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("safe_mask.vehicle_radius_m: the vehicle's radius is vehicle.radius_m: give it once"));
}

// The evaluation block names the landing target Table II judges on: it must be a shape of the
// scene, and its visibility rule one of the two the paper uses.
TEST(SimulatorTest, TheEvaluationBlockNamesAShapeAndAKnownVisibilityRule) {
  const Scenario box = Load("box"), building = Load("building");
  ASSERT_TRUE(box.evaluation.has_value() && building.evaluation.has_value());
  EXPECT_EQ(box.evaluation->target_label, "box");
  EXPECT_EQ(box.evaluation->visible_when, "whole_target");
  EXPECT_EQ(building.evaluation->target_label, "roof");
  EXPECT_EQ(building.evaluation->visible_when, "part_of_safe_zone");
  testing::TempDir dir;
  std::string path;
  ASSERT_TRUE(FindScenarioFile("box", {PERCH_SCENARIO_DIR}, &path).ok());
  const std::string text = testing::ReadAll(path);
  const std::string block = R"("evaluation": {"target": "box", "visible_when": "whole_target"})";
  ASSERT_NE(text.find(block), std::string::npos);
  auto with = [&](const std::string& replacement) {
    std::string t = text;
    t.replace(t.find(block), block.size(), replacement);
    Scenario scenario;
    return LoadScenario(dir.Write("e.json", t), &scenario);
  };
  Status s = with(R"("evaluation": {"target": "crate"})");
  EXPECT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("evaluation.target: no shape of the scene is labelled \"crate\""));
  s = with(R"("evaluation": {"target": "box", "visible_when": "sometimes"})");
  EXPECT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("evaluation.visible_when: must be \"whole_target\" or \"part_of_safe_zone\""));
  s = with(R"("evaluation": {"visible_when": "whole_target"})");
  EXPECT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("evaluation.target"));
  EXPECT_TRUE(with(R"("evaluation": {"target": "box"})").ok()) << "whole_target by default";
}

}  // namespace
}  // namespace perch::sim
