// MainWindow's planning half: the Plan dock's edits as undoable re-plans on the kept run, what
// an applied option asks for (a re-plan or a replay), the closed loop flown from the window, the
// export dialog on the plan shown, and the figures (the 3D view at any resolution, Fig. 5).
#include <algorithm>

#include <QDir>
#include <QDockWidget>
#include <QFileDialog>
#include <QFileInfo>
#include <QInputDialog>
#include <QLabel>
#include <QMessageBox>
#include <QSaveFile>
#include <QUndoStack>

#include "engine/core/log.h"
#include "engine/vehicle/export_source.h"
#include "ui/export_dialog.h"
#include "ui/flight_dialog.h"
#include "ui/information_chart.h"
#include "ui/main_window.h"
#include "ui/objective_panel.h"
#include "ui/parameters_panel.h"
#include "ui/pipeline_worker.h"
#include "ui/planning_controller.h"
#include "ui/planning_edit.h"
#include "ui/replay_controller.h"
#include "ui/timeline.h"
#include "ui/vtk_view.h"
#include "ui/workspace_controller.h"

namespace perch::ui {

void MainWindow::ConnectPlanning() {
  connect(objective_panel_, &ObjectivePanel::PlanningEdited, this,
          [this](const PlanningOptions& before, const PlanningOptions& after, const QString& what) {
            undo_stack()->push(new PlanningEditCommand(before, after, what, [this](const PlanningOptions& p) { ApplyPlanning(p); }));
          });
  connect(objective_panel_, &ObjectivePanel::HistoryRequested, planning_, &PlanningController::ShowHistory);
  connect(planning_, &PlanningController::PlanShown, this, [this](const std::shared_ptr<const PlanPreview>& preview) {
    objective_panel_->ShowPlan(preview);
    const auto& history = planning_->history();
    const auto shown = std::find(history.begin(), history.end(), preview);
    const int index = shown == history.end() ? static_cast<int>(history.size()) - 1 : static_cast<int>(shown - history.begin());
    objective_panel_->SetHistory(static_cast<int>(history.size()), index);
    objective_panel_->chart()->SetHighlighted(index);
  });
  connect(replay_, &ReplayController::FlightPlanned, planning_, &PlanningController::AddFlightIteration);
  connect(replay_, &ReplayController::FlightFinished, this, &MainWindow::OnFlightFinished);
  connect(planning_, &PlanningController::HistoryChanged, this, [this] {
    // A replay's planning iterations are the analyst's re-plans on it.
    std::vector<ChartIteration> iterations;
    for (const auto& p : planning_->history()) {
      iterations.push_back({static_cast<int>(iterations.size()), p->plan.trajectory.t0(), p->plan.to_site, p->plan.terms.j2,
                            p->plan.terms.j3, p->shares.exploitation, p->shares.exploration});
    }
    objective_panel_->chart()->SetIterations(std::move(iterations));
  });
}

void MainWindow::OnOptionsApplied(const PipelineOptions& options) {
  if (auto level = ParseLogLevel(options.run.log_level)) SetLogLevel(*level);
  scene_view_->ShowVehicle(options.vehicle);  // the site is drawn as the applied vehicle's footprint
  objective_panel_->SetPlanning(options.planning);
  if (workspace_->applying()) return;
  workspace_->MarkDirty();
  if (replay_->running() && replay_options_ && SamePerception(*replay_options_, options)) return;  // planned at its end
  const std::shared_ptr<const RunOutcome>& run = replay_->last_result();
  if (!replay_->running() && run && run->ok && SamePerception(run->options, options)) {
    planning_->RequestReplan(options);
    return;
  }
  // New perception or field options: run again from the frame the analyst is on (the
  // frames before it keep their results, the later ones wait for the new run).
  if (session_) StartReplay(timeline_->current_frame());
}

void MainWindow::OnReplayFinished(bool ok) {
  replay_options_.reset();
  const std::shared_ptr<const RunOutcome>& run = replay_->last_result();
  planning_->SetRun(ok ? run : nullptr);
  if (ok && run) {
    PipelineOptions applied = parameters_panel_->applied();
    applied.mission.first_frame = run->options.mission.first_frame;
    if (OptionsToJson(applied) != OptionsToJson(run->options)) planning_->RequestReplan(parameters_panel_->applied());
  }
  emit ReplayFinished(ok);
}

void MainWindow::ApplyPlanning(const PlanningOptions& planning) {
  objective_panel_->SetPlanning(planning);
  parameters_panel_->ApplyPlanning(planning);  // OptionsApplied: re-plans
}

bool MainWindow::SaveSceneImage(const QString& path, const QSize& size_px, QString* error) {
  const QImage image = scene_view_->RenderImage(size_px, error);
  if (image.isNull()) return false;
  QSaveFile file(path);
  if (!file.open(QIODevice::WriteOnly) || !image.save(&file, "PNG") || !file.commit()) {
    if (error) *error = tr("%1: %2").arg(path, file.errorString());
    return false;
  }
  stage_label_->setText(tr("3D view saved to %1 (%2×%3)").arg(path).arg(size_px.width()).arg(size_px.height()));
  return true;
}

void MainWindow::SaveSceneImageDialog() {
  const QSize window_size = scene_view_->size() * scene_view_->devicePixelRatioF();
  const QStringList sizes = {QString("%1×%2 (the view)").arg(window_size.width()).arg(window_size.height()),
                             "1920×1080", "2560×1440", "3840×2160", "7680×4320"};
  bool ok = false;
  const QString choice =
      QInputDialog::getItem(this, tr("Save 3D view"), tr("Resolution (pixels):"), sizes, 3, false, &ok);
  if (!ok) return;
  const QStringList wh = choice.section(' ', 0, 0).split(QString::fromUtf8("×"));
  const QString path = QFileDialog::getSaveFileName(this, tr("Save 3D view as PNG"), "scene.png", tr("PNG image (*.png)"));
  if (path.isEmpty()) return;
  QString error;
  if (!SaveSceneImage(path, QSize(wh.value(0).toInt(), wh.value(1).toInt()), &error)) {
    QMessageBox::warning(this, tr("3D view not saved"), error);
  }
}

void MainWindow::SaveChartDialog() {
  const QString path = QFileDialog::getSaveFileName(this, tr("Save the Fig. 5 chart"), "fig5.svg",
                                                    tr("SVG drawing (*.svg);;PNG image (*.png)"));
  if (path.isEmpty()) return;
  QString error;
  if (!objective_panel_->chart()->SaveImage(path, QSize(1200, 600), &error)) {
    QMessageBox::warning(this, tr("Chart not saved"), error);
  }
}

ExportDialog* MainWindow::OpenExportDialog(QString* error) {
  const std::shared_ptr<const PlanPreview>& plan = planning_->shown();
  const std::shared_ptr<const RunOutcome>& run = replay_->last_result();
  if (!plan || !plan->ok || !run || !run->plan_start) {
    if (error) *error = tr("No landing plan to export: replay the session or fly it first.");
    return nullptr;
  }
  PipelineOptions options = parameters_panel_->applied();
  options.planning = plan->planning;
  options.vehicle = plan->vehicle;
  PlanStart start = *run->plan_start;  // the session's camera and origin; the plan's own start
  start.state = plan->start;
  start.t0 = plan->start_t;
  const auto& history = planning_->history();
  const auto index = std::find(history.begin(), history.end(), plan) - history.begin();
  const QString name = history.empty() ? tr("the plan shown") : tr("the plan shown (%1 of %2)").arg(index + 1).arg(history.size());
  const ExportSource source =
      ExportSourceOfPlan(plan->plan.trajectory, plan->plan.objective, options, start, run->field.get(), name.toStdString());
  auto* dialog = new ExportDialog(source, this);
  dialog->setAttribute(Qt::WA_DeleteOnClose);
  connect(dialog, &ExportDialog::ViolationsChanged, scene_view_, &VtkView::ShowViolations);
  scene_view_->ShowViolations({});
  dialog->Review();  // marks its failures, now that the view listens
  dialog->show();
  return dialog;
}

void MainWindow::FlyDialog() {
  const QString parent_dir = session_folder_.isEmpty() ? QDir::homePath() : QFileInfo(session_folder_).absolutePath();
  if (auto job = AskForFlight(this, parent_dir)) StartFlight(*job);
}

void MainWindow::StartFlight(const FlightJob& job) {
  workspace_->Leave();  // the open session's unsaved work stays recoverable
  session_.reset();
  session_folder_.clear();
  site_.reset();
  scene_view_->ShowSite(std::nullopt);
  setWindowTitle(tr("Perch — flying %1").arg(QString::fromStdString(job.scenario)));
  planning_->BeginFlight();
  for (QDockWidget* dock : docks_) {
    if (dock->objectName() == "planDock") dock->raise();  // the plans and Fig. 5 as they are made
  }
  replay_->StartFlight(job);
}

void MainWindow::OnFlightFinished(const std::shared_ptr<const FlightRun>& run) {
  last_flight_ = run;
  if (!run->ok) {
    if (!run->cancelled) {  // not modal: the window (and --screenshot's exit) carries on
      auto* box = new QMessageBox(QMessageBox::Warning, tr("The flight failed"), run->message, QMessageBox::Ok, this);
      box->setAttribute(Qt::WA_DeleteOnClose);
      box->open();
    }
    emit FlightFinished(false, run->message);
    return;
  }
  // The recorded session, for its images and its workspace; the views keep what the flight drew.
  const QString folder = QString::fromStdString(run->folder);
  ValidationReport report;
  session_ = LoadSession(run->folder, &report, LoadOptions());
  if (session_) {
    session_folder_ = folder;
    setWindowTitle(QString("Perch — %1").arg(QFileInfo(folder).fileName()));
    replay_->AdoptSession(&*session_, folder);
    objective_panel_->SetDefaults(OptionsForSession(*session_).planning);
    workspace_->Open(folder, *session_);
  } else {
    PERCH_LOG(kError, "gui") << run->folder << ": the flown session does not open (" << report.errors() << " errors)";
  }
  parameters_panel_->SetOptions(run->options);  // what the flight flew with
  parameters_panel_->Apply();
  planning_->EndFlight(replay_->last_result());
  emit FlightFinished(true, run->message);
}

}  // namespace perch::ui
