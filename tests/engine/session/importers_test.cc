#include "engine/session/importers.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "engine/session/session.h"
#include "tests/support/temp_dir.h"

namespace perch {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// A small ASL folder: 5 frames at 20 Hz, a 200 Hz body trajectory moving along x, and the
// camera mounted 10 cm forward of the body looking down.
std::string WriteAslFolder(const testing::TempDir& dir) {
  const fs::path mav0 = dir.path() / "mav0";
  fs::create_directories(mav0 / "cam0/data");
  fs::create_directories(mav0 / "state_groundtruth_estimate0");
  std::ofstream(mav0 / "cam0/sensor.yaml") <<
      "sensor_type: camera\n"
      "T_BS:\n  cols: 4\n  rows: 4\n"
      "  data: [1.0, 0.0, 0.0, 0.1,\n         0.0, -1.0, 0.0, 0.0,\n         0.0, 0.0, -1.0, 0.0,\n"
      "         0.0, 0.0, 0.0, 1.0]\n"
      "rate_hz: 20\nresolution: [64, 48]\ncamera_model: pinhole\n"
      "intrinsics: [50.0, 51.0, 31.5, 23.5] #fu, fv, cu, cv\n"
      "distortion_model: radial-tangential\n"
      "distortion_coefficients: [-0.2, 0.05, 0.001, -0.0005]\n";
  std::ofstream cams(mav0 / "cam0/data.csv");
  cams << "#timestamp [ns],filename\n";
  const long long t0 = 1403636579763555584LL;
  for (int i = 0; i < 5; ++i) {
    const long long t = t0 + i * 50000000LL;  // 20 Hz
    cams << t << "," << t << ".png\n";
    cv::Mat image(48, 64, CV_8UC1, cv::Scalar(40 * i));
    cv::imwrite((mav0 / "cam0/data" / (std::to_string(t) + ".png")).string(), image);
  }
  std::ofstream poses(mav0 / "state_groundtruth_estimate0/data.csv");
  poses << "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z []\n";
  for (int k = -10; k < 25; ++k) {  // 200 Hz, from before the first frame to t0 + 120 ms
    const long long t = t0 + k * 5000000LL;
    poses << t << "," << 0.01 * k << ",0.0,1.5,1.0,0.0,0.0,0.0\n";
  }
  return mav0.string();
}

TEST(EurocImportTest, ImportsInterpolatesAndAppliesTheExtrinsics) {
  testing::TempDir dir;
  const std::string source = WriteAslFolder(dir);
  ImportSummary summary;
  const std::string out = dir.File("session");
  ASSERT_TRUE(ImportEuroc(source, out, {}, &summary).ok());
  EXPECT_EQ(summary.frames, 3);  // frames 3 and 4 (150, 200 ms) lie after the last pose
  EXPECT_EQ(summary.skipped, 2);
  ValidationReport report;
  const std::optional<Session> s = LoadSession(out, &report);
  ASSERT_TRUE(s.has_value()) << report.problems.at(0).ToString();
  EXPECT_EQ(s->camera.fy, 51.0);
  EXPECT_EQ(s->camera.distortion[0], -0.2);
  // Frame 1 is at t0 + 50 ms: the body is at x = 0.10 m; the camera 0.1 m further forward.
  EXPECT_NEAR(s->frames[1].world_from_camera.translation.x(), 0.20, 1e-9);
  EXPECT_NEAR(s->frames[1].world_from_camera.translation.z(), 1.5, 1e-9);
  // The camera looks down: its z axis is the world's -z.
  const Eigen::Vector3d axis = s->frames[1].world_from_camera.rotation * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(axis.z(), -1.0, 1e-9);
  // camera_from_body is the inverse of T_BS.
  EXPECT_NEAR((s->camera_from_body * Eigen::Vector3d(0.1, 0, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(s->frames[2].timestamp_s - s->frames[0].timestamp_s, 0.1, 1e-6);
}

TEST(EurocImportTest, BadInputsAreNamed) {
  testing::TempDir dir;
  const std::string source = WriteAslFolder(dir);
  ImportSummary summary;
  std::ofstream(source + "/cam0/sensor.yaml") << "T_BS: {data: [1, 2]}\nresolution: [64, 48]\n";
  Status s = ImportEuroc(source, dir.File("a"), {}, &summary);
  EXPECT_THAT(s.message(), HasSubstr("sensor.yaml: T_BS: expected 16 numbers"));
  EXPECT_FALSE(fs::exists(dir.File("a")));
  EXPECT_THAT(ImportEuroc(dir.File("nowhere"), dir.File("b"), {}, &summary).message(), HasSubstr("sensor.yaml"));
  fs::remove(source + "/cam0/sensor.yaml");
  WriteAslFolder(dir);
  std::ofstream(source + "/state_groundtruth_estimate0/data.csv", std::ios::app) << "oops,1,2\n";
  s = ImportEuroc(source, dir.File("c"), {}, &summary);
  EXPECT_THAT(s.message(), HasSubstr("data.csv: line 37"));
  EXPECT_FALSE(fs::exists(dir.File("c")));
}

TEST(ImageImportTest, BrightonBeachFlightImportsIntoAValidSession) {
  const fs::path images = fs::path(PERCH_SHARED_DATA_DIR) / "brighton_beach/images";
  if (!fs::is_directory(images)) GTEST_SKIP() << "skipped: ../shared/data not found";
  testing::TempDir dir;
  ImportSummary summary;
  const std::string out = dir.File("brighton");
  ASSERT_TRUE(ImportGeotaggedImages(images.string(), out, {}, &summary).ok());
  ValidationReport report;
  const std::optional<Session> s = LoadSession(out, &report);
  ASSERT_TRUE(s.has_value()) << report.problems.at(0).ToString();
  ASSERT_EQ(s->frames.size(), 18u);
  EXPECT_FALSE(s->intrinsics_calibrated);
  EXPECT_NEAR(s->camera.fx, 2340, 100);  // the data's README: roughly 2340 px
  ASSERT_TRUE(s->geodetic_origin.has_value());
  // Three lawn-mower lines: within a line consecutive centres are 13-14 m apart, about 40 m up.
  std::vector<double> steps;
  for (std::size_t i = 1; i < s->frames.size(); ++i) {
    steps.push_back((s->frames[i].world_from_camera.translation - s->frames[i - 1].world_from_camera.translation).norm());
  }
  std::vector<double> sorted = steps;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_GE(sorted[sorted.size() / 2], 13.0);
  EXPECT_LE(sorted[sorted.size() / 2], 14.0);
  EXPECT_EQ(std::count_if(steps.begin(), steps.end(), [](double d) { return d >= 13.0 && d <= 14.2; }), 15);
  for (const Frame& f : s->frames) {
    EXPECT_NEAR(f.world_from_camera.translation.z(), 40.0, 1.0);
    // Nadir: the optical axis points down within a degree.
    EXPECT_LT((f.world_from_camera.rotation * Eigen::Vector3d::UnitZ()).z(), -0.9998);
  }
}

TEST(ImageImportTest, PhotosWithoutGeotagsAreRefused) {
  testing::TempDir dir;
  fs::create_directories(dir.path() / "photos");
  cv::imwrite(dir.File("photos/plain.jpg"), cv::Mat(48, 64, CV_8UC3, cv::Scalar(1, 2, 3)));
  ImportSummary summary;
  const Status s = ImportGeotaggedImages(dir.File("photos"), dir.File("out"), {}, &summary);
  EXPECT_THAT(s.message(), HasSubstr("plain.jpg: no EXIF GPS position"));
  EXPECT_FALSE(fs::exists(dir.File("out")));
  EXPECT_THAT(ImportGeotaggedImages(dir.File("nowhere"), dir.File("o2"), {}, &summary).message(),
              HasSubstr("not a folder"));
}

}  // namespace
}  // namespace perch
