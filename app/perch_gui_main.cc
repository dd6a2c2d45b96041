// perch-gui [SESSION] [--replay] [--frame N] [--screenshot FILE] [--bench-replan N]
// perch-gui SCENARIO --fly [--objective NAME] [--seed N] [--perception P] [--out DIR] [--screenshot FILE]
// The analyst's desktop front end. --replay runs the session through the engine at once; --fly
// flies the scenario's closed loop (recorded into DIR, or a temporary folder); with --screenshot
// the picture is taken when the replay or the flight has finished and its landing plan is shown
// (exit 1 when it fails).
#include <cstdio>
#include <memory>
#include <optional>

#include <QApplication>
#include <QCommandLineParser>
#include <QElapsedTimer>
#include <QPixmap>
#include <QStatusBar>
#include <QTemporaryDir>
#include <QTimer>

#include "app/gui_benchmark.h"
#include "engine/core/version.h"
#include "engine/planning/planning_options.h"
#include "ui/main_window.h"
#include "ui/pipeline_worker.h"
#include "ui/planning_controller.h"
#include "ui/process_tuning.h"
#include "ui/theme.h"
#include "ui/timeline.h"
#include "ui/vtk_view.h"

namespace {

// Shows the run's plan `index` (-1: leaves the newest); false (and exits 2) when it has none such.
bool ShowPlan(perch::ui::MainWindow* window, int index) {
  if (index < 0) return true;
  const int plans = static_cast<int>(window->planning()->history().size());
  if (index >= plans) {
    std::fprintf(stderr, "perch-gui: --plan %d: the run has plans 0 to %d\n", index, plans - 1);
    QApplication::exit(2);
    return false;
  }
  window->planning()->ShowHistory(index);
  return true;
}

// Waits until the run's plans are in and the 3D view shows everything at full detail (its cloud
// is drawn coarse for a moment after each change), with the run's plan `plan` shown (-1: the
// newest), grabs the whole window and quits with 0 (1 when the file cannot be written or the
// view never settles).
void ScheduleScreenshot(perch::ui::MainWindow* window, const QString& path, int plan = -1) {
  constexpr int kTimeoutMs = 60000;  // software OpenGL on a loaded 2-core machine can be slow
  constexpr int kPollMs = 100;
  window->scene_view()->RequestRender();  // a render after whatever the window shows now
  auto* poll = new QTimer(window);
  auto waited = std::make_shared<QElapsedTimer>();
  waited->start();
  auto plan_shown = std::make_shared<bool>(plan < 0);
  QObject::connect(poll, &QTimer::timeout, window, [window, path, poll, waited, plan, plan_shown] {
    if (!*plan_shown && !window->planning()->busy()) {  // the run's plans are in: show the one asked for
      poll->stop();
      if (!ShowPlan(window, plan)) return;
      *plan_shown = true;
      poll->start();
      return;
    }
    if (!*plan_shown || !window->scene_view()->at_full_detail() || window->planning()->busy()) {
      if (waited->elapsed() < kTimeoutMs) return;
      std::fprintf(stderr, "perch-gui: the 3D view did not render within %d s\n", kTimeoutMs / 1000);
      QApplication::exit(1);
      return;
    }
    poll->stop();
    const QPixmap shot = window->Snapshot();
    if (shot.isNull() || !shot.save(path, "PNG")) {
      std::fprintf(stderr, "perch-gui: cannot write the screenshot %s\n", qPrintable(path));
      QApplication::exit(1);
      return;
    }
    std::printf("wrote %s (%dx%d)\n", qPrintable(path), shot.width(), shot.height());
    QApplication::exit(0);
  });
  poll->start(kPollMs);
}

// The flight --fly asks for; nothing, with `error`, for a bad argument.
std::optional<perch::ui::FlightJob> FlightFromArguments(const QCommandLineParser& parser, const QStringList& positional,
                                                        const QCommandLineOption& objective,
                                                        const QCommandLineOption& seed, const QCommandLineOption& perception,
                                                        const QCommandLineOption& out, QString* error) {
  if (positional.size() != 1) {
    *error = "--fly needs one SCENARIO (a name, such as rooftop, or a scenario file)";
    return std::nullopt;
  }
  perch::ui::FlightJob job;
  job.scenario = positional.front().toStdString();
  if (parser.isSet(objective)) job.objective = parser.value(objective).toStdString();
  perch::ObjectiveTerms terms;
  if (!perch::ParseObjective(job.objective, &terms)) {
    *error = QString("--objective %1: expected J1, J1+4, J1-2, J1+5, J1-3 or J1-2-3").arg(parser.value(objective));
    return std::nullopt;
  }
  if (parser.isSet(seed)) {
    bool number = false;
    job.seed = parser.value(seed).toInt(&number);
    if (!number || job.seed < 0) {
      *error = QString("--seed %1: expected a whole number >= 0").arg(parser.value(seed));
      return std::nullopt;
    }
  }
  if (parser.isSet(perception)) job.perception = parser.value(perception).toStdString();
  if (job.perception != "emulated" && job.perception != "vision") {
    *error = QString("--perception %1: expected emulated or vision").arg(parser.value(perception));
    return std::nullopt;
  }
  if (parser.isSet(out)) job.out = parser.value(out).toStdString();
  return job;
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
  QCommandLineOption frame_option(
      "frame", "Show frame N (0 = the first, as perch replay --first-frame counts) once SESSION is open, or once the replay has finished.",
      "N");
  parser.addOption(frame_option);
  QCommandLineOption fly_option("fly", "Fly SCENARIO's closed loop at once (with --screenshot: shoot when it has landed).");
  parser.addOption(fly_option);
  QCommandLineOption objective_option("objective", "With --fly: J1, J1+4, J1-2, J1+5, J1-3 or J1-2-3 (default J1-2-3).", "NAME");
  parser.addOption(objective_option);
  QCommandLineOption seed_option("seed", "With --fly: the flight's seed (default 1).", "N");
  parser.addOption(seed_option);
  QCommandLineOption perception_option("perception", "With --fly: emulated (default) or vision.", "P");
  parser.addOption(perception_option);
  QCommandLineOption out_option("out", "With --fly: the folder the flight is recorded into (default: a temporary one).", "DIR");
  parser.addOption(out_option);
  QCommandLineOption plan_option("plan", "With --fly or --replay and --screenshot: show the run's plan N (0 = its first) in the picture.", "N");
  parser.addOption(plan_option);
  QCommandLineOption bench_option(
      "bench-replan", "With --replay: after it, N weight changes; print how long each took to reach the screen, exit.", "N");
  parser.addOption(bench_option);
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
  int bench_edits = 0;
  if (parser.isSet(bench_option)) {
    bench_edits = parser.value(bench_option).toInt();
    if (bench_edits < 1 || !parser.isSet(replay_option)) {
      std::fprintf(stderr, "perch-gui: --bench-replan %s: expected a number of edits >= 1, with --replay\n",
                   qPrintable(parser.value(bench_option)));
      return 2;
    }
  }
  if (parser.isSet(replay_option) && positional.isEmpty()) {
    std::fprintf(stderr, "perch-gui: --replay needs a SESSION\n");
    return 2;
  }
  const bool screenshot = parser.isSet(screenshot_option);
  std::optional<perch::ui::FlightJob> flight;
  if (parser.isSet(fly_option)) {
    QString error;
    flight = FlightFromArguments(parser, positional, objective_option, seed_option, perception_option,
                                 out_option, &error);
    if (!flight) {
      std::fprintf(stderr, "perch-gui: %s\n", qPrintable(error));
      return 2;
    }
  }
  QTemporaryDir flight_dir;  // the default home of a --fly flight's session: gone at exit
  if (flight && flight->out.empty()) {
    flight->out = (flight_dir.path() + "/" + QString::fromStdString(flight->scenario)).toStdString();
  }
  perch::ui::MainWindow window(/*persist_layout=*/!screenshot);
  if (!positional.isEmpty() && !flight) {
    QString problems;
    if (!window.OpenSession(positional.front(), &problems)) {
      std::fprintf(stderr, "%s\nperch-gui: %s: not a valid session\n", qPrintable(problems),
                   qPrintable(positional.front()));
      return 2;
    }
  }
  int frame = -1;  // -1: wherever the window goes by itself
  if (parser.isSet(frame_option)) {
    bool number = false;
    const int n = parser.value(frame_option).toInt(&number);
    const int frames = window.session() ? static_cast<int>(window.session()->frames.size()) : 0;
    if (!number || n < 0 || n >= frames) {
      std::fprintf(stderr, "perch-gui: --frame %s: %s\n", qPrintable(parser.value(frame_option)),
                   frames ? qPrintable(QString("the session has frames 0 to %1").arg(frames - 1)) : "needs a SESSION");
      return 2;
    }
    frame = n;
  }
  window.show();
  int plan = -1;  // -1: the newest
  if (parser.isSet(plan_option)) {
    bool number = false;
    plan = parser.value(plan_option).toInt(&number);
    if (!number || plan < 0) {
      std::fprintf(stderr, "perch-gui: --plan %s: expected a plan number >= 0\n", qPrintable(parser.value(plan_option)));
      return 2;
    }
  }
  if (flight) {
    const QString path = screenshot ? parser.value(screenshot_option) : QString();
    QObject::connect(&window, &perch::ui::MainWindow::FlightFinished, &window, [&window, path, plan](bool ok, const QString& message) {
      if (path.isEmpty()) return;
      if (!ok) {
        std::fprintf(stderr, "perch-gui: the flight failed: %s\n", qPrintable(message));
        QApplication::exit(1);
        return;
      }
      ScheduleScreenshot(&window, path, plan);
    });
    window.StartFlight(*flight);
    return app.exec();
  }
  if (frame >= 0 && !parser.isSet(replay_option)) window.timeline()->SetCurrentFrame(frame);
  if (parser.isSet(replay_option)) {
    const QString path = screenshot ? parser.value(screenshot_option) : QString();
    QObject::connect(&window, &perch::ui::MainWindow::ReplayFinished, &window, [&window, path, frame, bench_edits, plan](bool ok) {
      if (ok && frame >= 0) window.timeline()->SetCurrentFrame(frame);
      if (bench_edits > 0) {
        if (!ok) QApplication::exit(1);
        else perch::app::StartReplanBenchmark(&window, bench_edits);
        return;
      }
      if (path.isEmpty()) return;
      if (!ok) {
        const auto& result = window.last_result();
        std::fprintf(stderr, "perch-gui: the replay failed: %s\n", result ? qPrintable(result->message) : "no result");
        QApplication::exit(1);
        return;
      }
      ScheduleScreenshot(&window, path, plan);
    });
    window.StartReplay();
  } else if (screenshot) {
    ScheduleScreenshot(&window, parser.value(screenshot_option));
  }
  return app.exec();
}
