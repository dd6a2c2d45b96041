// The session loader and validator: a valid session round-trips, and every rejection class of
// issue 3 is caught with a message that names the file and the field, without a crash.
#include "engine/session/session.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "engine/session/image_io.h"
#include "tests/support/temp_dir.h"

namespace perch {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using Json = nlohmann::ordered_json;

constexpr int kWidth = 64, kHeight = 48;

cv::Mat TestImage(int seed, int width = kWidth, int height = kHeight) {
  cv::Mat image(height, width, CV_8UC1);
  cv::randu(image, seed, 255);
  return image;
}

// Writes a valid three-frame session into `folder`.
Session WriteValidSession(const std::string& folder) {
  Session s;
  s.name = "test";
  s.camera = CameraModel::Pinhole(kWidth, kHeight, 50, 50, 31.5, 23.5);
  s.camera.distortion = {-0.1, 0.01, 0, 0, 0};
  s.mission.interest_point_m = Eigen::Vector3d(1, 2, 3);
  s.geodetic_origin = GeodeticOrigin{50.8, -0.1, 45.0};
  fs::create_directories(fs::path(folder) / "images");
  for (int i = 0; i < 3; ++i) {
    Frame f;
    f.id = "f" + std::to_string(i);
    f.timestamp_s = 0.1 * i;
    f.image = "images/" + f.id + ".png";
    f.world_from_camera.translation = Eigen::Vector3d(0.5 * i, 0, 2);
    f.world_from_camera.rotation = Eigen::Quaterniond(0, 1, 0, 0);  // looking down
    EXPECT_TRUE(WritePng((fs::path(folder) / f.image).string(), TestImage(i + 1)).ok());
    s.frames.push_back(f);
  }
  EXPECT_TRUE(WriteSessionJson(s, folder).ok());
  return s;
}

class SessionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = dir_.File("session");
    WriteValidSession(folder_);
  }
  std::string SessionFile() const { return folder_ + "/session.json"; }
  void EditJson(const std::function<void(Json&)>& edit) {
    Json j = Json::parse(testing::ReadAll(SessionFile()));
    edit(j);
    std::ofstream(SessionFile()) << j.dump(1);
  }
  // Loads, expects failure, and returns every problem as text.
  std::string Rejection() {
    ValidationReport report;
    LoadOptions options;
    options.decode_images = true;
    EXPECT_FALSE(LoadSession(folder_, &report, options).has_value());
    EXPECT_GT(report.errors(), 0);
    std::string all;
    for (const Problem& p : report.problems) all += p.ToString() + "\n";
    return all;
  }
  std::string Image(int i) const { return folder_ + "/images/f" + std::to_string(i) + ".png"; }

  testing::TempDir dir_;
  std::string folder_;
};

TEST_F(SessionTest, ValidSessionLoadsAndRoundTrips) {
  ValidationReport report;
  LoadOptions options;
  options.decode_images = true;
  std::optional<Session> s = LoadSession(folder_, &report, options);
  ASSERT_TRUE(s.has_value()) << (report.problems.empty() ? "" : report.problems[0].ToString());
  EXPECT_TRUE(report.problems.empty());
  EXPECT_EQ(s->frames.size(), 3u);
  EXPECT_EQ(s->camera.distortion[0], -0.1);
  EXPECT_EQ(s->frames[2].world_from_camera.translation.x(), 1.0);
  EXPECT_EQ(*s->mission.interest_point_m, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(s->geodetic_origin->latitude_deg, 50.8);
  // Writing what was read gives the same bytes.
  const std::string before = testing::ReadAll(SessionFile());
  ASSERT_TRUE(WriteSessionJson(*s, folder_).ok());
  EXPECT_EQ(testing::ReadAll(SessionFile()), before);
}

TEST_F(SessionTest, MissingFolderOrSessionJson) {
  ValidationReport report;
  EXPECT_FALSE(LoadSession(dir_.File("nowhere"), &report).has_value());
  EXPECT_THAT(report.problems.at(0).ToString(), HasSubstr("not a session folder"));
  fs::remove(SessionFile());
  EXPECT_THAT(Rejection(), HasSubstr("session.json: missing"));
}

TEST_F(SessionTest, EmptyGarbageAndTruncatedJson) {
  std::ofstream(SessionFile()) << "";
  EXPECT_THAT(Rejection(), HasSubstr("session.json: empty file"));
  std::ofstream(SessionFile()) << "\x89PNG\x01\x02 binary garbage";
  EXPECT_THAT(Rejection(), HasSubstr("not valid JSON"));
  WriteValidSession(folder_);
  const std::string text = testing::ReadAll(SessionFile());
  std::ofstream(SessionFile()) << text.substr(0, text.size() / 2);
  EXPECT_THAT(Rejection(), HasSubstr("not valid JSON (damaged or truncated?)"));
}

TEST_F(SessionTest, UnknownOrMissingSchemaVersion) {
  EditJson([](Json& j) { j["schema_version"] = 99; });
  EXPECT_THAT(Rejection(), HasSubstr("schema_version: unknown schema_version 99 (this build reads 1 to 2)"));
  EditJson([](Json& j) { j.erase("schema_version"); });
  EXPECT_THAT(Rejection(), HasSubstr("schema_version: missing"));
}

TEST_F(SessionTest, WrongJsonTypes) {
  EditJson([](Json& j) {
    j["camera"]["width"] = "64";
    j["frames"][1]["timestamp_s"] = true;
    j["frames"][2] = 7;
  });
  const std::string why = Rejection();
  EXPECT_THAT(why, HasSubstr("session.json: camera.width: expected an integer, got a string"));
  EXPECT_THAT(why, HasSubstr("frames[1].timestamp_s: expected a number, got a boolean"));
  EXPECT_THAT(why, HasSubstr("frames[2]: expected an object"));
}

TEST_F(SessionTest, MissingIntrinsics) {
  EditJson([](Json& j) { j["camera"].erase("intrinsics"); });
  EXPECT_THAT(Rejection(), HasSubstr("camera.intrinsics: missing"));
}

TEST_F(SessionTest, NonFiniteValues) {
  // JSON has no NaN; an overflowing literal is how a non-finite value gets into a file.
  std::string text = testing::ReadAll(SessionFile());
  const auto at = text.find("\"fx\": 50");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 8, "\"fx\": 1e999");
  std::ofstream(SessionFile()) << text;
  EXPECT_THAT(Rejection(), HasSubstr("session.json: non-finite number 1e999 at line"));
  EXPECT_THAT(Rejection(), HasSubstr("(key 'fx')"));
}

TEST_F(SessionTest, NonPositiveFocalLengthAndPrincipalPointOutside) {
  EditJson([](Json& j) {
    j["camera"]["intrinsics"]["fy"] = 0;
    j["camera"]["intrinsics"]["cx"] = 70;
  });
  const std::string why = Rejection();
  EXPECT_THAT(why, HasSubstr("camera.intrinsics.fy: focal length must be positive"));
  EXPECT_THAT(why, HasSubstr("camera.intrinsics.cx: principal point outside the image"));
}

TEST_F(SessionTest, UnknownLensModelOrCoefficients) {
  EditJson([](Json& j) { j["camera"]["lens"]["model"] = "kannala"; });
  EXPECT_THAT(Rejection(), HasSubstr("camera.lens.model: unknown lens model 'kannala'"));
  EditJson([](Json& j) { j["camera"]["lens"] = {{"model", "equidistant"}, {"coefficients", {1, 2}}}; });
  EXPECT_THAT(Rejection(), HasSubstr("camera.lens.coefficients: expected 4 numbers"));
}

TEST_F(SessionTest, MissingImage) {
  fs::remove(Image(1));
  EXPECT_THAT(Rejection(), HasSubstr("frames[1].image: images/f1.png: missing"));
}

TEST_F(SessionTest, UnreadableImage) {
  fs::remove(Image(1));
  fs::create_directory(Image(1));  // a folder where the file should be cannot be read
  EXPECT_THAT(Rejection(), HasSubstr("frames[1].image: images/f1.png: is a folder"));
}

TEST_F(SessionTest, TruncatedPngIsDetectedNotHalfDecoded) {
  const std::string bytes = testing::ReadAll(Image(0));
  std::ofstream(Image(0), std::ios::binary) << bytes.substr(0, bytes.size() - 20);
  EXPECT_THAT(Rejection(), HasSubstr("frames[0].image: images/f0.png: PNG truncated"));
}

TEST_F(SessionTest, CorruptPngChunkIsDetected) {
  std::string bytes = testing::ReadAll(Image(0));
  bytes[bytes.size() / 2] ^= 0x5A;
  std::ofstream(Image(0), std::ios::binary) << bytes;
  EXPECT_THAT(Rejection(), HasSubstr("CRC mismatch"));
}

TEST_F(SessionTest, TruncatedJpegIsDetectedNotHalfDecoded) {
  EditJson([](Json& j) { j["frames"][0]["image"] = "images/f0.jpg"; });
  std::vector<unsigned char> jpeg;
  ASSERT_TRUE(cv::imencode(".jpg", TestImage(3), jpeg));
  const std::string path = folder_ + "/images/f0.jpg";
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(jpeg.data()), jpeg.size() / 2);
  EXPECT_THAT(Rejection(), HasSubstr("frames[0].image: images/f0.jpg: JPEG truncated"));
  // The whole file is fine.
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(jpeg.data()), jpeg.size());
  ValidationReport report;
  EXPECT_TRUE(LoadSession(folder_, &report).has_value());
}

TEST_F(SessionTest, GarbageImage) {
  std::ofstream(Image(2), std::ios::binary) << "this is not an image at all";
  EXPECT_THAT(Rejection(), HasSubstr("frames[2].image: images/f2.png: not a PNG, JPEG or PFM image"));
}

TEST_F(SessionTest, ImageSizeDiffersFromTheCamera) {
  ASSERT_TRUE(WritePng(Image(2), TestImage(9, 80, 48)).ok());
  EXPECT_THAT(Rejection(), HasSubstr("images/f2.png: image is 80x48, the camera is 64x48"));
}

TEST_F(SessionTest, NonFinitePosition) {
  std::string text = testing::ReadAll(SessionFile());
  const auto frame1 = text.find("\"f1\"");
  ASSERT_NE(frame1, std::string::npos);
  const auto value = text.find("0.5", text.find("\"position_m\"", frame1));
  text.replace(value, 3, "-1e400");
  std::ofstream(SessionFile()) << text;
  const std::string why = Rejection();
  EXPECT_THAT(why, HasSubstr("non-finite number -1e400 at line"));
  EXPECT_THAT(why, HasSubstr("(key 'position_m')"));
}

TEST_F(SessionTest, NonUnitQuaternion) {
  EditJson([](Json& j) { j["frames"][0]["world_from_camera"]["quaternion_wxyz"] = {0.5, 0.5, 0.5, 0.6}; });
  EXPECT_THAT(Rejection(), HasSubstr("frames[0].world_from_camera.quaternion_wxyz: not a unit quaternion"));
}

TEST_F(SessionTest, TimestampsThatRepeatOrGoBackwards) {
  EditJson([](Json& j) { j["frames"][1]["timestamp_s"] = 0.0; });
  EXPECT_THAT(Rejection(), HasSubstr("frames[1].timestamp_s: repeats the previous frame's timestamp"));
  EditJson([](Json& j) {
    j["frames"][1]["timestamp_s"] = 0.1;
    j["frames"][2]["timestamp_s"] = 0.05;
  });
  EXPECT_THAT(Rejection(), HasSubstr("frames[2].timestamp_s: goes backwards"));
}

TEST_F(SessionTest, DuplicatedIdsOrImages) {
  EditJson([](Json& j) {
    j["frames"][1]["id"] = "f0";
    j["frames"][2]["image"] = "images/f0.png";
  });
  const std::string why = Rejection();
  EXPECT_THAT(why, HasSubstr("frames[1].id: duplicated frame id 'f0'"));
  EXPECT_THAT(why, HasSubstr("frames[2].image: image 'images/f0.png' used by an earlier frame too"));
}

TEST_F(SessionTest, PathsThatLeaveTheFolder) {
  // An image outside the folder that would otherwise pass every check.
  ASSERT_TRUE(WritePng(dir_.File("outside.png"), TestImage(4)).ok());
  fs::create_symlink(dir_.File("outside.png"), folder_ + "/images/link.png");
  EditJson([&](Json& j) {
    j["frames"][0]["image"] = dir_.File("outside.png");
    j["frames"][1]["image"] = "../outside.png";
    j["frames"][2]["image"] = "images/link.png";
  });
  const std::string why = Rejection();
  EXPECT_THAT(why, HasSubstr("frames[0].image: absolute path"));
  EXPECT_THAT(why, HasSubstr("frames[1].image: path '../outside.png' leaves the session folder"));
  EXPECT_THAT(why, HasSubstr("frames[2].image: path 'images/link.png' leads out of the session folder"));
}

TEST_F(SessionTest, AbsurdSizes) {
  EditJson([](Json& j) {
    j["camera"]["width"] = 100000;
    j["camera"]["height"] = 100000;
  });
  EXPECT_THAT(Rejection(), HasSubstr("more than 2^28 pixels"));
  EditJson([](Json& j) {
    j["camera"]["width"] = kWidth;
    j["camera"]["height"] = kHeight;
    j["frames"] = Json::array();
    for (long long i = 0; i <= kMaxFrames; ++i) j["frames"].push_back(0);
  });
  EXPECT_THAT(Rejection(), HasSubstr("frames: 1000001 frames: more than 10^6"));
}

TEST_F(SessionTest, PoseJumpIsAWarningNotAnError) {
  EditJson([](Json& j) { j["frames"][2]["world_from_camera"]["position_m"] = {40.0, 0.0, 2.0}; });
  ValidationReport report;
  ASSERT_TRUE(LoadSession(folder_, &report).has_value());
  ASSERT_EQ(report.warnings(), 1);
  EXPECT_THAT(report.problems[0].ToString(),
              HasSubstr("frames[2].world_from_camera: warning: the pose jumps more than 10 m (faster than 30 m/s) "
                        "from the previous frame 1 time (largest 39.5 m)"));
  // The same jump over two seconds is a survey's next photo (20 m/s), not a glitch.
  EditJson([](Json& j) {
    const double t1 = j["frames"][1]["timestamp_s"];
    for (std::size_t i = 2; i < j["frames"].size(); ++i) j["frames"][i]["timestamp_s"] = t1 + 2.0 * static_cast<double>(i - 1);
  });
  ValidationReport spaced;
  ASSERT_TRUE(LoadSession(folder_, &spaced).has_value());
  EXPECT_EQ(spaced.warnings(), 0) << spaced.problems.at(0).ToString();
}

TEST_F(SessionTest, EveryProblemIsListedInOnePass) {
  EditJson([](Json& j) {
    j["camera"]["intrinsics"]["fx"] = -1;
    j["frames"][0]["world_from_camera"]["quaternion_wxyz"] = {2, 0, 0, 0};
  });
  fs::remove(Image(2));
  ValidationReport report;
  EXPECT_FALSE(LoadSession(folder_, &report).has_value());
  EXPECT_EQ(report.errors(), 3);
}

}  // namespace
}  // namespace perch
