// The planning controller: re-plans the last run's landing trajectory on the PlanningWorker's
// thread as the analyst changes the objective, its weights or the interest point, and shows the
// plans in the 3D view. Requests are debounced (a spin box dragged through ten values plans
// once, for the last); a newer request supersedes an older one still waiting, and a plan older
// than the one shown is never shown. Every plan shown for the run is kept: the history the
// objective panel's slider steps through.
//
//   PlanningController planning(scene_view);
//   planning.SetRun(outcome);                  // shows the plan the run made
//   planning.RequestReplan(options);           // later: PlanShown, then PlanOnScreen
#pragma once

#include <atomic>
#include <memory>
#include <optional>
#include <vector>

#include <QElapsedTimer>
#include <QObject>
#include <QThread>

#include "engine/pipeline/pipeline_options.h"
#include "engine/pipeline/run_result.h"
#include "ui/plan_preview.h"

class QTimer;

namespace perch::ui {

class PlanningWorker;
class VtkView;

class PlanningController : public QObject {
  Q_OBJECT

 public:
  // The debounce: a request waits this long for a newer one, ms.
  static constexpr int kDebounceMs = 15;

  explicit PlanningController(VtkView* view, QObject* parent = nullptr);
  ~PlanningController() override;

  // The run to plan on (null: none; the view's plan is cleared). Its own plan is shown first.
  void SetRun(std::shared_ptr<const RunResult> run);
  // Re-plans on the run with `options` once no newer request has come for kDebounceMs.
  void RequestReplan(const PipelineOptions& options);
  // A flight under way: no run to re-plan on yet; each planning iteration joins the history as
  // the flight makes it, and the view shows it.
  void BeginFlight();
  void AddFlightIteration(std::shared_ptr<const PlanPreview> iteration);
  // The flight's end: re-plans from now on are made on `run` (its perception; its start the
  // flight's), after the flight's iterations in the history.
  void EndFlight(std::shared_ptr<const RunResult> run);
  // Shows the history's plan `index` (0: the first of the run) in the view; the newest comes
  // back with the next re-plan.
  void ShowHistory(int index);

  bool has_run() const { return run_ != nullptr; }
  // A request sent or waiting that has not been answered.
  bool busy() const { return answered_ < requested_; }
  const std::shared_ptr<const PlanPreview>& shown() const { return shown_; }
  const std::vector<std::shared_ptr<const PlanPreview>>& history() const { return history_; }

 signals:
  // A plan is in the view now (the newest, or one of the history's).
  void PlanShown(std::shared_ptr<const perch::ui::PlanPreview> preview);
  // The first render after a re-plan was shown: `latency_ms` from its request (the debounce
  // included) to the trajectory on screen.
  void PlanOnScreen(int revision, double latency_ms);
  void HistoryChanged(int size);

 private:
  void Send();
  void OnPlanned(std::shared_ptr<const PlanPreview> preview);
  void Show(const std::shared_ptr<const PlanPreview>& preview);

  VtkView* view_;
  QThread thread_;
  PlanningWorker* worker_ = nullptr;
  std::shared_ptr<std::atomic<int>> latest_ = std::make_shared<std::atomic<int>>(0);
  int requested_ = 0;  // the newest revision asked for (sent or waiting)
  int answered_ = 0;   // the newest revision the worker has answered
  QTimer* debounce_ = nullptr;
  std::optional<PipelineOptions> pending_;
  std::shared_ptr<const RunResult> run_;
  std::shared_ptr<const PlanPreview> shown_;
  std::vector<std::shared_ptr<const PlanPreview>> history_;
  // Since the newest request, for PlanOnScreen; the revision waiting for its first render.
  QElapsedTimer since_request_;
  int awaiting_render_ = -1;
};

}  // namespace perch::ui
