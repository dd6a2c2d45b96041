// perch-gui [SESSION] [--replay] [--screenshot FILE]: the analyst's desktop front end.
// --replay runs the session through the engine at once; with --screenshot the picture is taken
// when the replay has finished (exit 1 when it fails).
#include <cstdio>

#include <QApplication>
#include <QCommandLineParser>
#include <QPixmap>
#include <QStatusBar>
#include <QTimer>

#include "engine/core/version.h"
#include "ui/main_window.h"
#include "ui/pipeline_worker.h"
#include "ui/process_tuning.h"
#include "ui/theme.h"
#include "ui/vtk_view.h"

namespace {

// Waits for the 3D view's first completed frame, then for the event loop to settle, grabs the
// whole window and quits with 0 (1 when the file cannot be written or nothing rendered).
void ScheduleScreenshot(perch::ui::MainWindow* window, const QString& path) {
  constexpr int kTimeoutMs = 60000;  // software OpenGL on a loaded 2-core machine can be slow
  window->scene_view()->RequestRender();  // a render after whatever the window shows now
  auto* timeout = new QTimer(window);
  timeout->setSingleShot(true);
  QObject::connect(timeout, &QTimer::timeout, window, [] {
    std::fprintf(stderr, "perch-gui: the 3D view did not render within %d s\n", kTimeoutMs / 1000);
    QApplication::exit(1);
  });
  timeout->start(kTimeoutMs);
  QObject::connect(
      window->scene_view(), &perch::ui::VtkView::FrameRendered, window,
      [window, path, timeout] {
        timeout->stop();
        QTimer::singleShot(300, window, [window, path] {
          const QPixmap shot = window->Snapshot();
          if (shot.isNull() || !shot.save(path, "PNG")) {
            std::fprintf(stderr, "perch-gui: cannot write the screenshot %s\n", qPrintable(path));
            QApplication::exit(1);
            return;
          }
          std::printf("wrote %s (%dx%d)\n", qPrintable(path), shot.width(), shot.height());
          QApplication::exit(0);
        });
      },
      Qt::SingleShotConnection);
}

}  // namespace

int main(int argc, char** argv) {
  perch::ui::TuneAllocatorForResponsiveness();
  perch::ui::SetSceneSurfaceFormat();
  QApplication app(argc, argv);
  QApplication::setOrganizationName("Perch");
  QApplication::setApplicationName("perch-gui");
  QApplication::setApplicationVersion(perch::kVersion);
  QApplication::setStyle("Fusion");

  QCommandLineParser parser;
  parser.setApplicationDescription(
      "Perch ground station: vision-based rooftop landing site evaluation and trajectory "
      "generation for micro air vehicles.");
  parser.addHelpOption();
  parser.addVersionOption();
  parser.addPositionalArgument("session", "A flight session folder (holding session.json).",
                               "[SESSION]");
  QCommandLineOption screenshot_option(
      "screenshot", "Show the window, render it once, save a PNG of the whole window to FILE, exit.",
      "FILE");
  parser.addOption(screenshot_option);
  QCommandLineOption theme_option("theme", "light or dark (default: the last one chosen in View > Theme).", "THEME");
  parser.addOption(theme_option);
  QCommandLineOption replay_option("replay", "Replay SESSION at once (with --screenshot: shoot when it has finished).");
  parser.addOption(replay_option);
  parser.process(app);  // --help, --version and unknown options exit here (code 0 / 1)

  if (parser.isSet(theme_option) && parser.value(theme_option) != "light" && parser.value(theme_option) != "dark") {
    std::fprintf(stderr, "perch-gui: --theme %s: expected light or dark\n", qPrintable(parser.value(theme_option)));
    return 2;
  }
  perch::ui::ApplyTheme(parser.isSet(theme_option)
                            ? (parser.value(theme_option) == "dark" ? perch::ui::Theme::kDark : perch::ui::Theme::kLight)
                            : perch::ui::SavedTheme());
  const QStringList positional = parser.positionalArguments();
  if (positional.size() > 1) {
    std::fprintf(stderr, "perch-gui: expected at most one SESSION, got %lld\n",
                 static_cast<long long>(positional.size()));
    return 2;
  }
  if (parser.isSet(replay_option) && positional.isEmpty()) {
    std::fprintf(stderr, "perch-gui: --replay needs a SESSION\n");
    return 2;
  }
  const bool screenshot = parser.isSet(screenshot_option);
  perch::ui::MainWindow window(/*persist_layout=*/!screenshot);
  if (!positional.isEmpty()) {
    QString problems;
    if (!window.OpenSession(positional.front(), &problems)) {
      std::fprintf(stderr, "%s\nperch-gui: %s: not a valid session\n", qPrintable(problems),
                   qPrintable(positional.front()));
      return 2;
    }
  }
  window.show();
  if (parser.isSet(replay_option)) {
    if (screenshot) {
      const QString path = parser.value(screenshot_option);
      QObject::connect(&window, &perch::ui::MainWindow::ReplayFinished, &window, [&window, path](bool ok) {
        if (!ok) {
          const auto& result = window.last_result();
          std::fprintf(stderr, "perch-gui: the replay failed: %s\n", result ? qPrintable(result->message) : "no result");
          QApplication::exit(1);
          return;
        }
        ScheduleScreenshot(&window, path);
      });
    }
    window.StartReplay();
  } else if (screenshot) {
    ScheduleScreenshot(&window, parser.value(screenshot_option));
  }
  return app.exec();
}
