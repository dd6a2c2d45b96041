#include "app/gui_benchmark.h"

#include <algorithm>
#include <cstdio>
#include <memory>
#include <vector>

#include <QApplication>
#include <QDoubleSpinBox>
#include <QElapsedTimer>
#include <QTimer>

#include "ui/objective_panel.h"
#include "ui/main_window.h"
#include "ui/planning_controller.h"

namespace perch::app {
namespace {

constexpr int kPlanTimeoutMs = 30000;
constexpr int kPauseMs = 200;  // between edits: each is a change of its own, not a drag

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * (v.size() - 1) + 0.5)];
}

struct Bench {
  ui::MainWindow* window;
  int edits;
  int done = 0;
  double alpha2 = 1;
  std::vector<double> latency_ms, worker_ms;
  QTimer timeout;
  QElapsedTimer since_edit;
};

void Edit(const std::shared_ptr<Bench>& b) {
  auto* spin = qobject_cast<QDoubleSpinBox*>(b->window->objective_panel()->EditorFor("alpha2"));
  b->timeout.start(kPlanTimeoutMs);
  b->since_edit.start();  // the edit's own work (undo, options, panels) counts too
  spin->setValue(b->done % 2 == 0 ? b->alpha2 * 1.5 : b->alpha2);
}

}  // namespace

void StartReplanBenchmark(ui::MainWindow* window, int edits) {
  auto b = std::make_shared<Bench>();
  b->window = window;
  b->edits = edits;
  b->timeout.setSingleShot(true);
  QObject::connect(&b->timeout, &QTimer::timeout, window, [] {
    std::fprintf(stderr, "perch-gui: --bench-replan: no plan on screen within %d s\n", kPlanTimeoutMs / 1000);
    QApplication::exit(1);
  });
  auto* spin = qobject_cast<QDoubleSpinBox*>(window->objective_panel()->EditorFor("alpha2"));
  if (!spin->isEnabled()) {  // the objective has no J2: the benchmark's edit would change nothing
    std::fprintf(stderr, "perch-gui: --bench-replan needs an objective with J2 (J1-2 or J1-2-3)\n");
    QApplication::exit(2);
    return;
  }
  b->alpha2 = spin->value();
  QObject::connect(window->planning(), &ui::PlanningController::PlanOnScreen, window, [b](int, double) {
    if (!b->timeout.isActive()) return;  // the run's own plan, before the first edit
    b->timeout.stop();
    b->latency_ms.push_back(b->since_edit.nsecsElapsed() / 1e6);
    b->worker_ms.push_back(b->window->planning()->shown()->worker_ms);
    if (++b->done < b->edits) {
      QTimer::singleShot(kPauseMs, b->window, [b] { Edit(b); });
      return;
    }
    std::printf(
        "re-plan on screen (weight change to first render, %d edits of alpha2): median %.1f ms, p90 %.1f ms\n"
        "baseline, the worker alone (plan and footprints): median %.1f ms, p90 %.1f ms\n",
        b->edits, Quantile(b->latency_ms, 0.5), Quantile(b->latency_ms, 0.9), Quantile(b->worker_ms, 0.5),
        Quantile(b->worker_ms, 0.9));
    QApplication::exit(0);
  });
  QTimer::singleShot(1000, window, [b] { Edit(b); });  // once the run's own plan is drawn
}

}  // namespace perch::app
