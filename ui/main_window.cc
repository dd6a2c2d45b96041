#include "ui/main_window.h"

#include <algorithm>
#include <utility>

#include <QAction>
#include <QCloseEvent>
#include <QDockWidget>
#include <QDragEnterEvent>
#include <QDropEvent>
#include <QFileDialog>
#include <QFileInfo>
#include <QKeySequence>
#include <QLabel>
#include <QMenu>
#include <QMessageBox>
#include <QMimeData>
#include <QPainter>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QSettings>
#include <QStatusBar>
#include <QToolButton>
#include <QUndoStack>
#include <QVBoxLayout>

#include "engine/core/log.h"
#include "engine/core/version.h"
#include "engine/pipeline/pipeline_observer.h"
#include "engine/pipeline/run_result.h"
#include "ui/image_dock.h"
#include "ui/image_view.h"
#include "ui/layers_dock.h"
#include "ui/log_panel.h"
#include "ui/objective_panel.h"
#include "ui/parameters_panel.h"
#include "ui/planning_controller.h"
#include "ui/pipeline_worker.h"
#include "ui/replay_controller.h"
#include "ui/site_dock.h"
#include "ui/timeline.h"
#include "ui/vtk_view.h"

// perch.qrc is compiled into the static perch_ui library, whose resource initialiser the linker
// drops unless something refers to it: Q_INIT_RESOURCE must run outside any namespace.
static void InitPerchResources() { Q_INIT_RESOURCE(perch); }

namespace perch::ui {
namespace {
// Bump when the docks change so an old saved layout is not applied to a new set of docks.
constexpr int kLayoutVersion = 3;
constexpr int kMaxRecentSessions = 8;
}  // namespace

MainWindow::MainWindow(bool persist_layout, QWidget* parent) : QMainWindow(parent), persist_layout_(persist_layout) {
  InitPerchResources();
  setObjectName("mainWindow");
  setWindowTitle("Perch");
  setWindowIcon(QIcon(":/perch/perch.svg"));
  setDockOptions(QMainWindow::AnimatedDocks | QMainWindow::AllowTabbedDocks);
  setAcceptDrops(true);
  scene_view_ = new VtkView(this);
  timeline_ = new Timeline(this);
  auto* centre = new QWidget(this);
  auto* centre_layout = new QVBoxLayout(centre);
  centre_layout->setContentsMargins(0, 0, 0, 0);
  centre_layout->setSpacing(0);
  centre_layout->addWidget(scene_view_, 1);
  centre_layout->addWidget(timeline_);
  setCentralWidget(centre);
  BuildDocks();
  replay_ = new ReplayController(scene_view_, image_dock_, timeline_, this);
  planning_ = new PlanningController(scene_view_, this);
  workspace_ = new WorkspaceController(this, kLayoutVersion, parameters_panel_, notes_, timeline_, persist_layout_, this);
  BuildMenus();
  BuildStatusBar();
  resize(1440, 900);
  default_state_ = saveState(kLayoutVersion);
  if (persist_layout_) RestoreLayout();
  ConnectControllers();
  PERCH_LOG(kInfo, "gui") << "Perch " << kVersion << " ready";
}

MainWindow::~MainWindow() = default;

void MainWindow::ConnectControllers() {
  connect(parameters_panel_, &ParametersPanel::OptionsApplied, this, &MainWindow::OnOptionsApplied);
  connect(replay_, &ReplayController::FieldChanged, this, [this] { ChooseSiteAgain(); });
  connect(replay_, &ReplayController::ProgressChanged, this, &MainWindow::ShowProgress);
  connect(replay_, &ReplayController::StatusMessage, stage_label_, &QLabel::setText);
  connect(replay_, &ReplayController::BusyChanged, cancel_button_, &QWidget::setVisible);
  connect(replay_, &ReplayController::Finished, this, &MainWindow::OnReplayFinished);
  connect(replay_, &ReplayController::JobFinished, this, &MainWindow::OnJobFinished);
  connect(workspace_, &WorkspaceController::InterestPointChanged, this, [this](const std::optional<Eigen::Vector3d>& p) {
    scene_view_->ShowInterestPoint(p);
    ChooseSiteAgain();
    if (planning_->has_run() && !replay_->running()) planning_->RequestReplan(parameters_panel_->applied());
  });
  connect(workspace_, &WorkspaceController::StatusMessage, stage_label_, &QLabel::setText);
  connect(scene_view_, &VtkView::PointPicked, this,
          [this](double x, double y, double z) { PlaceInterestPoint(Eigen::Vector3d(x, y, z)); });
  connect(site_dock_, &SiteDock::InterestPointEntered, this, &MainWindow::PlaceInterestPoint);
  ConnectPlanning();
}

QDockWidget* MainWindow::AddDock(QWidget* content, const QString& title, const char* name, Qt::DockWidgetArea area) {
  auto* dock = new QDockWidget(title, this);
  dock->setObjectName(name);
  dock->setWidget(content);
  addDockWidget(area, dock);
  docks_.push_back(dock);
  return dock;
}

void MainWindow::BuildDocks() {
  image_dock_ = new ImageDock(this);
  site_dock_ = new SiteDock(this);
  parameters_panel_ = new ParametersPanel(this);
  objective_panel_ = new ObjectivePanel(this);
  notes_ = new QPlainTextEdit(this);
  notes_->setObjectName("notes");
  notes_->setPlaceholderText(tr("Notes on this session (saved with the workspace)"));
  log_panel_ = new LogPanel(this);
  QDockWidget* image = AddDock(image_dock_, tr("Image"), "imageDock", Qt::LeftDockWidgetArea);
  QDockWidget* parameters = AddDock(parameters_panel_, tr("Parameters"), "parametersDock", Qt::RightDockWidgetArea);
  QDockWidget* plan = AddDock(objective_panel_, tr("Plan"), "planDock", Qt::RightDockWidgetArea);
  QDockWidget* layers = AddDock(new LayersDock(scene_view_, this), tr("Layers"), "layersDock", Qt::RightDockWidgetArea);
  QDockWidget* site = AddDock(site_dock_, tr("Landing site"), "siteDock", Qt::RightDockWidgetArea);
  QDockWidget* notes = AddDock(notes_, tr("Notes"), "notesDock", Qt::RightDockWidgetArea);
  QDockWidget* log = AddDock(log_panel_, tr("Log"), "logDock", Qt::BottomDockWidgetArea);
  tabifyDockWidget(parameters, layers);
  tabifyDockWidget(layers, site);
  tabifyDockWidget(site, notes);
  tabifyDockWidget(notes, plan);
  site->raise();
  resizeDocks({image, parameters}, {460, 320}, Qt::Horizontal);
  resizeDocks({log}, {170}, Qt::Vertical);
  image->toggleViewAction()->setShortcut(QKeySequence(Qt::ALT | Qt::Key_1));
  parameters->toggleViewAction()->setShortcut(QKeySequence(Qt::ALT | Qt::Key_2));
  log->toggleViewAction()->setShortcut(QKeySequence(Qt::ALT | Qt::Key_3));
}

void MainWindow::BuildStatusBar() {
  stage_label_ = new QLabel(tr("Ready"), this);
  progress_ = new QProgressBar(this);
  progress_->setObjectName("progressBar");
  progress_->setRange(0, 1000);
  progress_->setMaximumWidth(260);
  progress_->setTextVisible(true);
  progress_->hide();
  cancel_button_ = new QToolButton(this);
  cancel_button_->setObjectName("cancelReplay");
  cancel_button_->setText(tr("Cancel"));
  cancel_button_->setToolTip(tr("Stop the replay or the simulation or import under way (Esc)"));
  cancel_button_->hide();
  connect(cancel_button_, &QToolButton::clicked, this, &MainWindow::CancelReplay);
  statusBar()->addWidget(stage_label_, 1);
  statusBar()->addPermanentWidget(progress_);
  statusBar()->addPermanentWidget(cancel_button_);
}

bool MainWindow::OpenSession(const QString& folder, QString* problems) {
  ValidationReport report;
  LoadOptions options;  // headers and structure: frames are decoded as they are shown
  std::optional<Session> session = LoadSession(folder.toStdString(), &report, options);
  QStringList lines;
  for (const Problem& p : report.problems) lines << QString::fromStdString(p.ToString());
  if (problems) *problems = lines.join('\n');
  if (!session) {
    PERCH_LOG(kError, "gui") << folder.toStdString() << ": not opened (" << report.errors() << " errors)";
    return false;
  }
  for (const QString& warning : lines) PERCH_LOG(kWarning, "gui") << warning.toStdString();
  workspace_->Leave();  // the previous session's unsaved work stays recoverable
  session_ = std::move(session);
  session_folder_ = folder;
  setWindowTitle(QString("Perch — %1").arg(QFileInfo(folder).fileName()));
  replay_->SetSession(&*session_, folder);
  site_.reset();
  std::vector<std::array<double, 3>> centres;
  std::vector<double> times;
  for (const Frame& f : session_->frames) {
    const Eigen::Vector3d& c = f.world_from_camera.translation;
    centres.push_back({c.x(), c.y(), c.z()});
    times.push_back(f.timestamp_s);
  }
  scene_view_->ShowFlightPath(centres);
  timeline_->SetFrameTimes(times);  // shows frame 0
  planning_->SetRun(nullptr);
  objective_panel_->SetDefaults(OptionsForSession(*session_).planning);  // what a preset puts back
  workspace_->Open(folder, *session_);
  QSettings settings;
  QStringList recent = settings.value("recentSessions").toStringList();
  recent.removeAll(folder);
  recent.prepend(folder);
  while (recent.size() > kMaxRecentSessions) recent.removeLast();
  settings.setValue("recentSessions", recent);
  UpdateRecentMenu();
  PERCH_LOG(kInfo, "gui") << "opened " << folder.toStdString() << ": " << session_->frames.size() << " frames, "
                          << session_->camera.width << "x" << session_->camera.height
                          << (session_->ground_truth ? ", with ground truth" : "");
  return true;
}

void MainWindow::OpenSessionReporting(const QString& folder) {
  QString problems;
  if (OpenSession(folder, &problems)) return;
  QMessageBox box(QMessageBox::Warning, tr("Not a valid session"),
                  tr("%1 cannot be opened. The session stays as it was.").arg(folder), QMessageBox::Ok, this);
  box.setObjectName("invalidSessionBox");
  box.setDetailedText(problems);
  box.exec();
}

void MainWindow::OpenSessionDialog() {
  const QString folder = QFileDialog::getExistingDirectory(this, tr("Open flight session"));
  if (!folder.isEmpty()) OpenSessionReporting(folder);
}

void MainWindow::UpdateRecentMenu() {
  if (!recent_menu_) return;
  recent_menu_->clear();
  const QStringList recent = QSettings().value("recentSessions").toStringList();
  for (const QString& folder : recent) {
    recent_menu_->addAction(folder, this, [this, folder] { OpenSessionReporting(folder); });
  }
  recent_menu_->setEnabled(!recent.isEmpty());
}

bool MainWindow::StartReplay(int first_frame) {
  if (!session_) return false;
  replay_options_ = parameters_panel_->applied();
  planning_->SetRun(nullptr);  // the new run's plan replaces the old one at its end
  return replay_->Start(parameters_panel_->applied(), first_frame);  // its interest point is the workspace's
}

void MainWindow::CancelReplay() { replay_->Cancel(); }

void MainWindow::ShowFrame(int index) { replay_->ShowFrame(index); }

void MainWindow::PlaceInterestPoint(const Eigen::Vector3d& point_m) { workspace_->PlaceInterestPoint(point_m); }

void MainWindow::ChooseSiteAgain() {
  const std::shared_ptr<const FieldSnapshot>& field = replay_->field();
  site_ = field ? SelectSite(field->candidates, workspace_->interest_point(), field->cell_m) : std::nullopt;
  scene_view_->ShowSite(site_);
  site_dock_->Show(workspace_->interest_point(), site_, field != nullptr, field ? field->candidates.size() : 0);
}

bool MainWindow::SaveRun(const QString& dir, QString* error) {
  const std::shared_ptr<const RunOutcome>& run = replay_->last_result();
  if (!run || !run->ok) {
    if (error) *error = tr("No finished run to save: replay the session first.");
    return false;
  }
  auto folder = BeginRunFolder(dir.toStdString());
  const Status s = folder.ok() ? CommitRunFolder(*run, folder->get()) : folder.status();
  if (!s.ok()) {
    if (error) *error = QString::fromStdString(s.message());
    return false;
  }
  stage_label_->setText(tr("Run saved to %1").arg(dir));
  return true;
}

void MainWindow::SaveRunDialog() {
  const QString dir = QFileDialog::getSaveFileName(this, tr("Save the run (a folder, as perch replay --out writes)"),
                                                   session_folder_ + "-run");
  if (dir.isEmpty()) return;
  QString error;
  if (!SaveRun(dir, &error)) QMessageBox::warning(this, tr("Run not saved"), error);
}

void MainWindow::StartSessionJob(const SessionJob& job) { replay_->StartJob(job); }

void MainWindow::OnJobFinished(bool ok, bool cancelled, const QString& message, const QString& folder) {
  emit SessionJobFinished(ok, message);
  if (ok) {
    OpenSessionReporting(folder);
    return;
  }
  stage_label_->setText(cancelled ? tr("Cancelled: nothing was written to %1").arg(folder) : tr("Failed: %1").arg(message));
  if (!cancelled) QMessageBox::warning(this, tr("The session was not made"), message);
}

void MainWindow::dragEnterEvent(QDragEnterEvent* event) {
  if (event->mimeData()->hasUrls()) event->acceptProposedAction();
}

void MainWindow::dropEvent(QDropEvent* event) {
  const QList<QUrl> urls = event->mimeData()->urls();
  if (urls.isEmpty() || !urls.front().isLocalFile()) return;
  QFileInfo info(urls.front().toLocalFile());
  OpenSessionReporting(info.isDir() ? info.absoluteFilePath() : info.absolutePath());  // a folder, or its session.json
  event->acceptProposedAction();
}

QPixmap MainWindow::Snapshot() {
  QPixmap shot = grab();
  if (!scene_view_->isVisible() || scene_view_->window() != this) return shot;  // hidden, or floating
  QPainter painter(&shot);
  painter.drawImage(QRect(scene_view_->mapTo(this, QPoint(0, 0)), scene_view_->size()), scene_view_->GrabScene());
  return shot;
}

void MainWindow::ShowProgress(double fraction, const QString& stage) {
  if (fraction < 0) {
    progress_->hide();
    stage_label_->setText(tr("Ready"));
    return;
  }
  progress_->setValue(static_cast<int>(std::min(1.0, fraction) * 1000));
  progress_->setFormat(QString("%1 %p%").arg(stage));
  progress_->show();
  stage_label_->setText(stage);
}

void MainWindow::ResetLayout() {
  restoreState(default_state_, kLayoutVersion);
  for (QDockWidget* dock : docks_) dock->show();
}

void MainWindow::SaveLayout() const {
  QSettings settings;
  settings.setValue("mainWindow/geometry", saveGeometry());
  settings.setValue("mainWindow/state", saveState(kLayoutVersion));
}

void MainWindow::RestoreLayout() {
  QSettings settings;
  restoreGeometry(settings.value("mainWindow/geometry").toByteArray());
  restoreState(settings.value("mainWindow/state").toByteArray(), kLayoutVersion);
}

void MainWindow::closeEvent(QCloseEvent* event) {
  if (!workspace_->MayClose()) {
    event->ignore();  // Cancel, or the save failed (the message said why): nothing is lost
    return;
  }
  if (persist_layout_) SaveLayout();
  event->accept();
}

ImageView* MainWindow::image_view() const { return image_dock_->view(); }
QUndoStack* MainWindow::undo_stack() const { return workspace_->undo_stack(); }
FrameCache& MainWindow::frame_cache() { return replay_->cache(); }
bool MainWindow::replay_running() const { return replay_->running(); }
const std::optional<Eigen::Vector3d>& MainWindow::interest_point() const { return workspace_->interest_point(); }
const std::shared_ptr<const RunOutcome>& MainWindow::last_result() const { return replay_->last_result(); }
bool MainWindow::workspace_dirty() const { return workspace_->dirty(); }
void MainWindow::set_recovery_prompt(std::function<bool(const QString&)> p) { workspace_->set_recovery_prompt(std::move(p)); }
void MainWindow::set_close_prompt(std::function<CloseAnswer()> p) { workspace_->set_close_prompt(std::move(p)); }
bool MainWindow::SaveWorkspaceNow() { return workspace_->Save(); }
void MainWindow::Autosave() { workspace_->Autosave(); }

}  // namespace perch::ui
