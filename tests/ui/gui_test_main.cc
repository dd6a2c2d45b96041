// main() for in-process GUI tests: one QApplication (with the OpenGL format VTK needs) for all
// cases, and QStandardPaths' test mode so QSettings never touches the user's real settings.
#include <gtest/gtest.h>

#include <QApplication>
#include <QStandardPaths>

#include "ui/process_tuning.h"
#include "ui/vtk_view.h"

int main(int argc, char** argv) {
  perch::ui::TuneAllocatorForResponsiveness();  // as perch-gui's main does
  ::testing::InitGoogleTest(&argc, argv);
  perch::ui::SetSceneSurfaceFormat();  // as perch-gui's main does
  QStandardPaths::setTestModeEnabled(true);
  QApplication app(argc, argv);
  QApplication::setOrganizationName("PerchTest");
  QApplication::setApplicationName("perch-gui-test");
  return RUN_ALL_TESTS();
}
