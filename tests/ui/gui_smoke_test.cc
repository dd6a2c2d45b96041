// Starts the real perch-gui with --screenshot (and --replay) in a real window (the test runs under
// xvfb-run) and checks the picture: the right size, not blank, the 3D ground grid drawn in the
// view, and after a replay the reconstruction in colour.
#include <cstdlib>
#include <filesystem>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include <QColor>
#include <QImage>

#include "tests/support/run_command.h"
#include "tests/support/temp_dir.h"

namespace perch {
namespace {

int RunGui(const std::string& args, std::string* output) {
  testing::CommandResult result = testing::RunCommand(std::string(PERCH_GUI_PATH) + " " + args);
  *output = result.output;
  return result.exit_code;
}

// Grid pixels are light, cool grey lines over a dark blue-grey gradient (ui/vtk_view.cc): bright
// (value > 90) with blue at least red. The background never gets that bright.
bool LooksLikeGrid(QRgb p) {
  return qGray(p) > 90 && qBlue(p) >= qRed(p) && qBlue(p) - qRed(p) < 80;
}

TEST(GuiSmokeTest, ScreenshotShowsTheWindowWithTheGroundGrid) {
  if (std::getenv("DISPLAY") == nullptr) GTEST_SKIP() << "no DISPLAY (run through ctest: xvfb-run)";
  testing::TempDir dir;
  const std::string png = dir.File("window.png");
  std::string output;
  ASSERT_EQ(RunGui("--screenshot " + png, &output), 0) << output;

  QImage image(QString::fromStdString(png));
  ASSERT_FALSE(image.isNull()) << "not a readable PNG: " << png;
  EXPECT_GE(image.width(), 1280);
  EXPECT_GE(image.height(), 720);

  // The central 3D view sits between the docks: sample the middle third of the window.
  const QRect centre(image.width() / 3, image.height() / 4, image.width() / 3, image.height() / 3);
  int grid = 0, dark = 0, total = 0;
  int row_crossings = 0;  // background-to-grid transitions along the middle row
  bool previous_grid = false;
  for (int y = centre.top(); y <= centre.bottom(); ++y) {
    for (int x = centre.left(); x <= centre.right(); ++x) {
      const QRgb p = image.pixel(x, y);
      const bool is_grid = LooksLikeGrid(p);
      grid += is_grid;
      dark += qGray(p) < 80;
      ++total;
      if (y == centre.center().y()) {
        row_crossings += is_grid && !previous_grid;
        previous_grid = is_grid;
      }
    }
  }
  const double grid_share = static_cast<double>(grid) / total;
  const double dark_share = static_cast<double>(dark) / total;
  EXPECT_GT(dark_share, 0.4) << "the view's dark background is missing (blank or white window?)";
  EXPECT_GT(grid_share, 0.01) << "too few grid pixels in the 3D view";
  EXPECT_LT(grid_share, 0.5) << "the view is mostly light: not a grid";
  EXPECT_GE(row_crossings, 4) << "the middle row crosses fewer than 4 grid lines";
}

TEST(GuiSmokeTest, ScreenshotIntoAMissingFolderFailsWithAMessage) {
  if (std::getenv("DISPLAY") == nullptr) GTEST_SKIP() << "no DISPLAY (run through ctest: xvfb-run)";
  testing::TempDir dir;
  std::string output;
  EXPECT_EQ(RunGui("--screenshot " + dir.File("missing/window.png"), &output), 1);
  EXPECT_NE(output.find("cannot write the screenshot"), std::string::npos) << output;
}

TEST(GuiSmokeTest, ANonSessionFolderIsRefused) {
  if (std::getenv("DISPLAY") == nullptr) GTEST_SKIP() << "no DISPLAY (run through ctest: xvfb-run)";
  testing::TempDir dir;
  std::string output;
  EXPECT_EQ(RunGui(dir.path().string() + " --screenshot " + dir.File("w.png"), &output), 2);
  EXPECT_NE(output.find("session.json: missing"), std::string::npos) << output;
  EXPECT_NE(output.find("not a valid session"), std::string::npos) << output;
}

// --replay --screenshot: a short box flight replayed to its end, then the picture; the field and
// the cloud colour the 3D view (the ground grid alone is grey).
TEST(GuiSmokeTest, ReplayScreenshotShowsTheReconstruction) {
  if (std::getenv("DISPLAY") == nullptr) GTEST_SKIP() << "no DISPLAY (run through ctest: xvfb-run)";
  testing::TempDir dir;
  const std::string session = dir.File("box");
  testing::CommandResult simulated =
      testing::RunCommand(std::string(PERCH_CLI_PATH) + " simulate box --frames 60 --out " + session);
  ASSERT_EQ(simulated.exit_code, 0) << simulated.output;
  const std::string png = dir.File("replayed.png");
  std::string output;
  // --frame: the image dock shows that frame at the end (a frame that does not exist: refused).
  // Frames are numbered from 0, as perch replay --first-frame and the reports number them.
  for (const char* bad : {"-1", "60", "x"}) {
    EXPECT_EQ(RunGui(session + " --replay --frame " + bad + " --screenshot " + png, &output), 2) << bad;
    EXPECT_NE(output.find(std::string("--frame ") + bad + ": "), std::string::npos) << output;
  }
  EXPECT_NE(output.find("the session has frames 0 to 59"), std::string::npos) << output;
  EXPECT_FALSE(std::filesystem::exists(png));
  ASSERT_EQ(RunGui(session + " --replay --frame 30 --screenshot " + png, &output), 0) << output;
  QImage image(QString::fromStdString(png));
  ASSERT_FALSE(image.isNull()) << png;
  EXPECT_GE(image.width(), 1280);
  EXPECT_GE(image.height(), 720);
  const QRect centre(image.width() / 3, image.height() / 4, image.width() / 3, image.height() / 3);
  int saturated = 0, total = 0;
  for (int y = centre.top(); y <= centre.bottom(); ++y) {
    for (int x = centre.left(); x <= centre.right(); ++x, ++total) {
      if (QColor(image.pixel(x, y)).hsvSaturation() > 120) ++saturated;
    }
  }
  EXPECT_GT(saturated, total / 50) << "no coloured field in the 3D view";
}

TEST(GuiSmokeTest, ReplayOfAnInvalidSessionFailsWithTheValidatorsMessage) {
  if (std::getenv("DISPLAY") == nullptr) GTEST_SKIP() << "no DISPLAY (run through ctest: xvfb-run)";
  testing::TempDir dir;
  dir.Write("session.json", "{\"schema_version\": 7}");
  std::string output;
  EXPECT_EQ(RunGui(dir.path().string() + " --replay --screenshot " + dir.File("w.png"), &output), 2);
  EXPECT_NE(output.find("unknown schema_version 7"), std::string::npos) << output;
  EXPECT_NE(output.find("not a valid session"), std::string::npos) << output;
}

// Every bad argument of --fly, --plan and --bench-replan is refused with exit 2 and a message
// naming it, before anything is flown.
TEST(GuiSmokeTest, BadFlightArgumentsAreRefusedByName) {
  if (std::getenv("DISPLAY") == nullptr) GTEST_SKIP() << "no DISPLAY (run through ctest: xvfb-run)";
  const std::pair<std::string, std::string> cases[] = {
      {"--fly", "--fly needs one SCENARIO"},
      {"rooftop --fly --objective J9", "--objective J9: expected J1, J1+4"},
      {"rooftop --fly --seed -3", "--seed -3: expected a whole number"},
      {"rooftop --fly --seed two", "--seed two: expected a whole number"},
      {"rooftop --fly --perception lidar", "--perception lidar: expected emulated or vision"},
      {"rooftop --fly --plan -1", "--plan -1: expected a plan number"},
      {"rooftop --replay --bench-replan 0", "--bench-replan 0: expected a number of edits"},
  };
  for (const auto& [args, message] : cases) {
    std::string output;
    EXPECT_EQ(RunGui(args, &output), 2) << args;
    EXPECT_NE(output.find(message), std::string::npos) << args << ": " << output;
  }
  // A scenario without a closed_loop block: the flight fails with the engine's reason, exit 1.
  testing::TempDir dir;
  std::string output;
  EXPECT_EQ(RunGui(std::string("box --fly --screenshot ") + dir.File("f.png"), &output), 1);
  EXPECT_NE(output.find("has no closed_loop block"), std::string::npos) << output;
  EXPECT_FALSE(std::filesystem::exists(dir.File("f.png")));
}

}  // namespace
}  // namespace perch
