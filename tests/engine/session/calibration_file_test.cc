// Camera files: OpenCV's calibration sample output read as it is (the real left_intrinsics.yml
// of ../shared/data/opencv_samples, read in place), scaled to another resolution, refused with
// the file and the reason, and given to the photo importer instead of EXIF's focal length.
#include "engine/session/calibration_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "engine/session/importers.h"
#include "engine/session/session.h"
#include "tests/support/temp_dir.h"

namespace perch {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string Write(const testing::TempDir& dir, const std::string& name, const std::string& text) {
  const std::string path = dir.File(name);
  std::ofstream(path) << text;
  return path;
}

std::string Calibration(const std::string& matrix, const std::string& distortion, int width = 4000, int height = 2250) {
  return "%YAML:1.0\n---\nimage_width: " + std::to_string(width) + "\nimage_height: " + std::to_string(height) +
         "\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ " + matrix +
         " ]\ndistortion_coefficients: !!opencv-matrix\n   rows: 5\n   cols: 1\n   dt: d\n   data: [ " + distortion +
         " ]\n";
}

TEST(CalibrationFileTest, ReadsOpenCvsCalibrationSampleOutput) {
  const fs::path file = fs::path(PERCH_SHARED_DATA_DIR) / "opencv_samples/left_intrinsics.yml";
  if (!fs::is_regular_file(file)) GTEST_SKIP() << "skipped: ../shared/data not found";
  CameraModel camera;
  ASSERT_TRUE(ReadOpenCvCalibration(file.string(), 640, 480, &camera).ok());
  EXPECT_NEAR(camera.fx, 535.9157, 1e-3);
  EXPECT_NEAR(camera.cx, 342.2832, 1e-3);
  EXPECT_NEAR(camera.distortion[0], -0.26637, 1e-5);
  EXPECT_NEAR(camera.distortion[4], 0.23839, 1e-5);
  // The same camera through images of twice the size.
  CameraModel big;
  ASSERT_TRUE(ReadOpenCvCalibration(file.string(), 1280, 960, &big).ok());
  EXPECT_NEAR(big.fx, 2 * camera.fx, 1e-9);
  EXPECT_NEAR(big.cx, (camera.cx + 0.5) * 2 - 0.5, 1e-9);
  EXPECT_EQ(big.distortion, camera.distortion);
}

TEST(CalibrationFileTest, RefusesWhatIsNotACalibrationWithTheFileAndTheReason) {
  testing::TempDir dir;
  CameraModel camera;
  auto message = [&](const std::string& path, int width = 4000, int height = 2250) {
    const Status s = ReadOpenCvCalibration(path, width, height, &camera);
    EXPECT_FALSE(s.ok());
    EXPECT_THAT(s.message(), HasSubstr(path));
    return s.message();
  };
  EXPECT_THAT(message(dir.File("none.yml")), HasSubstr("no such file"));
  EXPECT_THAT(message(Write(dir, "garbage.yml", "this: [is not\n")), HasSubstr("OpenCV"));
  EXPECT_THAT(message(Write(dir, "empty.yml", "%YAML:1.0\n---\nimage_width: 640\n")), HasSubstr("no camera_matrix"));
  EXPECT_THAT(message(Write(dir, "wide.yml",
                            "%YAML:1.0\n---\ncamera_matrix: !!opencv-matrix\n   rows: 2\n   cols: 3\n   dt: d\n"
                            "   data: [ 1, 0, 0, 0, 1, 0 ]\n")),
              HasSubstr("not 3 x 3"));
  EXPECT_THAT(message(Write(dir, "rational.yml",
                            "%YAML:1.0\n---\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
                            "   data: [ 2300, 0, 2000, 0, 2300, 1125, 0, 0, 1 ]\n"
                            "distortion_coefficients: !!opencv-matrix\n   rows: 8\n   cols: 1\n   dt: d\n"
                            "   data: [ 0, 0, 0, 0, 0, 0, 0, 0 ]\n")),
              HasSubstr("4 or 5"));
  const std::string good = Write(dir, "good.yml", Calibration("2340, 0, 2000, 0, 2340, 1125, 0, 0, 1", "-0.01, 0, 0, 0, 0"));
  EXPECT_THAT(message(good, 4000, 3000), HasSubstr("another aspect ratio"));
  EXPECT_THAT(message(Write(dir, "zero.yml", Calibration("0, 0, 2000, 0, 0, 1125, 0, 0, 1", "0, 0, 0, 0, 0"))),
              HasSubstr("no positive focal lengths"));
}

TEST(CalibrationFileTest, TheImporterTakesTheFileInsteadOfExif) {
  const fs::path images = fs::path(PERCH_SHARED_DATA_DIR) / "brighton_beach/images";
  if (!fs::is_directory(images)) GTEST_SKIP() << "skipped: ../shared/data not found";
  testing::TempDir dir;
  ImageImportOptions options;
  options.calibration_file =
      Write(dir, "lens.yml", Calibration("1170, 0, 1000, 0, 1170, 562, 0, 0, 1", "-0.012, 0.003, 0, 0, 0", 2000, 1125));
  ImportSummary summary;
  ASSERT_TRUE(ImportGeotaggedImages(images.string(), dir.File("s"), options, &summary).ok());
  ValidationReport report;
  const std::optional<Session> s = LoadSession(dir.File("s"), &report);
  ASSERT_TRUE(s.has_value());
  EXPECT_TRUE(s->intrinsics_calibrated);
  EXPECT_NEAR(s->camera.fx, 2340, 1e-9);  // the 2000 px calibration, scaled to the 4000 px photos
  EXPECT_NEAR(s->camera.distortion[0], -0.012, 1e-12);
  for (const std::string& w : summary.warnings) EXPECT_THAT(w, ::testing::Not(HasSubstr("from EXIF")));
  // A bad file: refused before anything is written.
  options.calibration_file = dir.File("missing.yml");
  const Status bad = ImportGeotaggedImages(images.string(), dir.File("t"), options, &summary);
  EXPECT_THAT(bad.message(), HasSubstr("missing.yml: no such file"));
  EXPECT_FALSE(fs::exists(dir.File("t")));
}

}  // namespace
}  // namespace perch
