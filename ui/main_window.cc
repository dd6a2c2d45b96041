#include "ui/main_window.h"

#include <algorithm>
#include <utility>

#include <QAction>
#include <QApplication>
#include <QCloseEvent>
#include <QDockWidget>
#include <QKeySequence>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QProgressBar>
#include <QSettings>
#include <QSignalBlocker>
#include <QStatusBar>

#include <QActionGroup>
#include <QButtonGroup>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QDragEnterEvent>
#include <QDropEvent>
#include <QFile>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QInputDialog>
#include <QListWidget>
#include <QMimeData>
#include <QPainter>
#include <QProcess>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QTimer>
#include <QRadioButton>
#include <QTemporaryDir>
#include <QToolButton>
#include <QUndoStack>
#include <QVBoxLayout>

#include "engine/core/log.h"
#include "engine/session/image_io.h"
#include "engine/session/session.h"
#include "engine/core/version.h"
#include "ui/image_view.h"
#include "ui/log_panel.h"
#include "ui/parameters_panel.h"
#include "ui/pipeline_worker.h"
#include "ui/theme.h"
#include "ui/timeline.h"
#include "ui/vtk_view.h"
#include "ui/workspace.h"

// perch.qrc is compiled into the static perch_ui library, whose resource initialiser the linker
// drops unless something refers to it: Q_INIT_RESOURCE must run outside any namespace.
static void InitPerchResources() { Q_INIT_RESOURCE(perch); }

namespace perch::ui {
namespace {
// Bump when the docks change so an old saved layout is not applied to a new set of docks.
constexpr int kLayoutVersion = 2;
constexpr int kMaxRecentSessions = 8;
constexpr int kDisplayIntervalMs = 30;  // one view update per tick: at most 33 a second
constexpr int kAutosaveDelayMs = 3000;  // after the last change: an edit is on disk within seconds
// The frame cache's budget: about 2.9 MB a frame at 752 x 480, so some 700 frames.
constexpr std::size_t kFrameCacheBytes = std::size_t{2} << 30;
}  // namespace

// One edit of the interest point: undo puts the previous one back (or none).
class InterestPointCommand : public QUndoCommand {
 public:
  InterestPointCommand(MainWindow* window, std::optional<Eigen::Vector3d> before, Eigen::Vector3d after)
      : window_(window), before_(before), after_(after) {
    setText(QObject::tr("Interest point (%1, %2, %3) m").arg(after.x(), 0, 'f', 2).arg(after.y(), 0, 'f', 2)
                .arg(after.z(), 0, 'f', 2));
  }
  void undo() override { window_->SetInterestPointNow(before_); }
  void redo() override { window_->SetInterestPointNow(after_); }

 private:
  MainWindow* window_;
  std::optional<Eigen::Vector3d> before_;
  Eigen::Vector3d after_;
};

MainWindow::MainWindow(bool persist_layout, QWidget* parent)
    : QMainWindow(parent), persist_layout_(persist_layout), cache_(kFrameCacheBytes) {
  InitPerchResources();
  setObjectName("mainWindow");
  setWindowTitle("Perch");
  setWindowIcon(QIcon(":/perch/perch.svg"));
  setDockOptions(QMainWindow::AnimatedDocks | QMainWindow::AllowTabbedDocks);

  setAcceptDrops(true);
  undo_stack_ = new QUndoStack(this);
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
  BuildMenus();
  BuildStatusBar();
  resize(1440, 900);
  default_state_ = saveState(kLayoutVersion);
  if (persist_layout_) RestoreLayout();

  connect(parameters_panel_, &ParametersPanel::OptionsApplied, this, [this](const PipelineOptions& options) {
    if (auto level = ParseLogLevel(options.run.log_level)) SetLogLevel(*level);
    if (applying_workspace_) return;
    MarkDirty();
    // New perception or field options: run again from the frame the analyst is on (the
    // frames before it keep their results, the later ones wait for the new run).
    if (session_) StartReplay(timeline_->current_frame());
  });
  display_timer_ = new QTimer(this);
  display_timer_->setSingleShot(true);
  display_timer_->setInterval(kDisplayIntervalMs);
  connect(display_timer_, &QTimer::timeout, this, &MainWindow::UpdateViewsOnce);
  autosave_timer_ = new QTimer(this);
  autosave_timer_->setSingleShot(true);
  autosave_timer_->setInterval(kAutosaveDelayMs);
  connect(autosave_timer_, &QTimer::timeout, this, &MainWindow::Autosave);
  connect(undo_stack_, &QUndoStack::indexChanged, this, [this] { MarkDirty(); });
  connect(notes_, &QPlainTextEdit::textChanged, this, [this] {
    if (!applying_workspace_) MarkDirty();
  });
  // A window for pictures and automation (no persisted layout) never asks and leaves an
  // autosave alone: the analyst's unsaved work waits for the next interactive start.
  if (persist_layout_) {
    recovery_prompt_ = [this](const QString& when) {
      return QMessageBox::question(this, tr("Recover unsaved work"),
                                   tr("This session has unsaved work from %1 (Perch did not close normally). "
                                      "Recover it?").arg(when)) == QMessageBox::Yes;
    };
  }
  close_prompt_ = [this] {
    const auto answer = QMessageBox::question(this, tr("Unsaved changes"),
                                              tr("Save the workspace of %1 before closing?").arg(session_folder_),
                                              QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel);
    return answer == QMessageBox::Save ? CloseAnswer::kSave
           : answer == QMessageBox::Discard ? CloseAnswer::kDiscard : CloseAnswer::kCancel;
  };
  connect(timeline_, &Timeline::CurrentFrameChanged, this, &MainWindow::ShowFrame);
  connect(scene_view_, &VtkView::PointPicked, this,
          [this](double x, double y, double z) { PlaceInterestPoint(Eigen::Vector3d(x, y, z)); });
  connect(image_view_, &ImageView::PixelInspected, inspector_, &QLabel::setText);
  StartWorkerThread();
  PERCH_LOG(kInfo, "gui") << "Perch " << kVersion << " ready";
}

MainWindow::~MainWindow() {
  cancel_.Cancel();
  worker_thread_.quit();
  worker_thread_.wait();  // the run stops at its next frame; its queued results are dropped
}

void MainWindow::StartWorkerThread() {
  RegisterWorkerTypes();
  worker_ = new PipelineWorker;
  worker_->moveToThread(&worker_thread_);
  connect(&worker_thread_, &QThread::finished, worker_, &QObject::deleteLater);
  connect(worker_, &PipelineWorker::FrameProcessed, this, &MainWindow::OnFrameProcessed);
  connect(worker_, &PipelineWorker::FieldUpdated, this, &MainWindow::OnField);
  connect(worker_, &PipelineWorker::SceneUpdated, this, &MainWindow::OnScene);
  connect(worker_, &PipelineWorker::Progress, this, &MainWindow::OnProgress);
  connect(worker_, &PipelineWorker::Finished, this, &MainWindow::OnFinished);
  worker_thread_.setObjectName("pipeline");
  worker_thread_.start();
}

void MainWindow::BuildDocks() {
  image_view_ = new ImageView(this);
  auto* image_panel = new QWidget(this);
  auto* image_layout = new QVBoxLayout(image_panel);
  image_layout->setContentsMargins(2, 2, 2, 2);
  auto* overlay_row = new QHBoxLayout;
  auto* overlays = new QButtonGroup(image_panel);
  const std::pair<ImageView::Overlay, QString> modes[] = {{ImageView::Overlay::kLanding, tr("Landing map")},
                                                          {ImageView::Overlay::kConfidence, tr("Confidence")},
                                                          {ImageView::Overlay::kDisparity, tr("Disparity")},
                                                          {ImageView::Overlay::kNone, tr("Image")}};
  for (const auto& [mode, name] : modes) {
    auto* button = new QRadioButton(name, image_panel);
    button->setObjectName(QString("overlay%1").arg(static_cast<int>(mode)));
    button->setChecked(mode == ImageView::Overlay::kLanding);
    overlays->addButton(button, static_cast<int>(mode));
    overlay_row->addWidget(button);
  }
  overlay_row->addStretch(1);
  image_layout->addLayout(overlay_row);
  legend_ = new QLabel(image_view_->LegendHtml(), image_panel);
  legend_->setObjectName("legend");
  image_layout->addWidget(legend_);
  image_layout->addWidget(image_view_, 1);
  inspector_ = new QLabel(tr("Hover over the image to inspect a pixel"), image_panel);
  inspector_->setObjectName("inspector");
  inspector_->setWordWrap(true);
  inspector_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  image_layout->addWidget(inspector_);
  connect(overlays, &QButtonGroup::idClicked, this, [this](int id) {
    image_view_->SetOverlay(static_cast<ImageView::Overlay>(id));
    legend_->setText(image_view_->LegendHtml());
  });
  image_dock_ = new QDockWidget(tr("Image"), this);
  image_dock_->setObjectName("imageDock");
  image_dock_->setWidget(image_panel);
  addDockWidget(Qt::LeftDockWidgetArea, image_dock_);
  BuildLayersDock();
  BuildSiteDock();

  parameters_panel_ = new ParametersPanel(this);
  parameters_dock_ = new QDockWidget(tr("Parameters"), this);
  parameters_dock_->setObjectName("parametersDock");
  parameters_dock_->setWidget(parameters_panel_);
  addDockWidget(Qt::RightDockWidgetArea, parameters_dock_);

  notes_ = new QPlainTextEdit(this);
  notes_->setObjectName("notes");
  notes_->setPlaceholderText(tr("Notes on this session (saved with the workspace)"));
  notes_dock_ = new QDockWidget(tr("Notes"), this);
  notes_dock_->setObjectName("notesDock");
  notes_dock_->setWidget(notes_);
  addDockWidget(Qt::RightDockWidgetArea, notes_dock_);

  log_panel_ = new LogPanel(this);
  log_dock_ = new QDockWidget(tr("Log"), this);
  log_dock_->setObjectName("logDock");
  log_dock_->setWidget(log_panel_);
  addDockWidget(Qt::BottomDockWidgetArea, log_dock_);

  tabifyDockWidget(parameters_dock_, layers_dock_);
  tabifyDockWidget(layers_dock_, site_dock_);
  tabifyDockWidget(site_dock_, notes_dock_);
  site_dock_->raise();
  resizeDocks({image_dock_, parameters_dock_}, {460, 320}, Qt::Horizontal);
  resizeDocks({log_dock_}, {170}, Qt::Vertical);
}

void MainWindow::BuildMenus() {
  QMenu* file = menuBar()->addMenu(tr("&File"));
  QAction* open = file->addAction(tr("&Open Session…"), this, &MainWindow::OpenSessionDialog);
  open->setShortcut(QKeySequence::Open);
  recent_menu_ = file->addMenu(tr("Open &Recent"));
  UpdateRecentMenu();
  file->addAction(tr("&New Simulated Session…"), this, &MainWindow::NewSimulatedSession);
  file->addAction(tr("&Import…"), this, &MainWindow::ImportSession);
  file->addSeparator();
  QAction* save = file->addAction(tr("Save &Workspace"), this, &MainWindow::SaveWorkspaceNow);
  save->setShortcut(QKeySequence::Save);
  QAction* replay = file->addAction(tr("&Replay"), this, [this] { StartReplay(); });
  replay->setShortcut(QKeySequence(Qt::Key_F5));
  QAction* cancel = file->addAction(tr("&Cancel Replay"), this, &MainWindow::CancelReplay);
  cancel->setShortcut(QKeySequence(Qt::Key_Escape));
  file->addSeparator();
  QAction* load_options = file->addAction(tr("&Load Options…"), parameters_panel_,
                                          &ParametersPanel::LoadFromFile);
  load_options->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_L));
  QAction* save_options = file->addAction(tr("&Save Options As…"), parameters_panel_,
                                          &ParametersPanel::SaveToFile);
  save_options->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_S));
  file->addSeparator();
  QAction* quit = file->addAction(tr("&Quit"), this, &QWidget::close);
  quit->setShortcut(QKeySequence::Quit);

  QMenu* edit = menuBar()->addMenu(tr("&Edit"));
  QAction* undo = undo_stack_->createUndoAction(this, tr("&Undo"));
  undo->setShortcut(QKeySequence::Undo);
  QAction* redo = undo_stack_->createRedoAction(this, tr("&Redo"));
  redo->setShortcut(QKeySequence::Redo);
  edit->addAction(undo);
  edit->addAction(redo);

  QMenu* playback = menuBar()->addMenu(tr("&Playback"));
  QAction* play = playback->addAction(tr("&Play / Pause"), timeline_, &Timeline::TogglePlay);
  play->setShortcut(QKeySequence(Qt::Key_Space));
  QAction* back = playback->addAction(tr("Frame &Back"), timeline_, &Timeline::StepBack);
  back->setShortcut(QKeySequence(Qt::Key_Comma));
  QAction* forward = playback->addAction(tr("Frame &Forward"), timeline_, &Timeline::StepForward);
  forward->setShortcut(QKeySequence(Qt::Key_Period));
  QAction* jump = playback->addAction(tr("&Jump to Time…"), this, [this] {
    bool ok = false;
    const double t = QInputDialog::getDouble(this, tr("Jump to time"), tr("Flight time (s):"), 0, 0, 1e6, 2, &ok);
    if (ok) timeline_->JumpToTime(t);
  });
  jump->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_J));

  QMenu* view = menuBar()->addMenu(tr("&View"));
  QAction* reset_view = view->addAction(tr("&Reset 3D View"), scene_view_, &VtkView::ResetView);
  reset_view->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_0));
  QAction* top_view = view->addAction(tr("&Top-down View"), scene_view_, &VtkView::TopView);
  top_view->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_T));
  QAction* fit_image = view->addAction(tr("&Fit Image"), image_view_, &ImageView::FitToView);
  fit_image->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_F));
  view->addSeparator();
  QMenu* theme = view->addMenu(tr("T&heme"));
  auto* themes = new QActionGroup(this);
  for (const auto& [name, value] : {std::pair{tr("&Light"), Theme::kLight}, std::pair{tr("&Dark"), Theme::kDark}}) {
    QAction* a = theme->addAction(name);
    a->setCheckable(true);
    a->setChecked(value == SavedTheme());
    themes->addAction(a);
    connect(a, &QAction::triggered, this, [value = value] {
      ApplyTheme(value);
      SaveTheme(value);
    });
  }
  QAction* follow = view->addAction(tr("F&ollow the Vehicle"));
  follow->setCheckable(true);
  connect(follow, &QAction::toggled, scene_view_, &VtkView::SetFollowVehicle);
  QAction* fit = view->addAction(tr("Fit &All"), scene_view_, &VtkView::FitAll);
  fit->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_A));
  view->addSeparator();
  for (QDockWidget* dock : {image_dock_, parameters_dock_, layers_dock_, site_dock_, notes_dock_, log_dock_}) {
    view->addAction(dock->toggleViewAction());
  }
  image_dock_->toggleViewAction()->setShortcut(QKeySequence(Qt::ALT | Qt::Key_1));
  parameters_dock_->toggleViewAction()->setShortcut(QKeySequence(Qt::ALT | Qt::Key_2));
  log_dock_->toggleViewAction()->setShortcut(QKeySequence(Qt::ALT | Qt::Key_3));
  view->addSeparator();
  view->addAction(tr("Reset &Layout"), this, &MainWindow::ResetLayout);

  QMenu* help = menuBar()->addMenu(tr("&Help"));
  QAction* shortcuts = help->addAction(tr("&Keyboard Shortcuts"), this, &MainWindow::ShowShortcuts);
  shortcuts->setShortcut(QKeySequence::HelpContents);
  help->addAction(tr("&About Perch"), this, &MainWindow::ShowAbout);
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
  cancel_button_->setToolTip(tr("Stop the replay (Esc)"));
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
  CancelReplay();
  if (dirty_) Autosave();  // the previous session's unsaved work stays recoverable
  applying_workspace_ = true;  // resetting the window is no edit
  ++generation_;  // whatever the previous session's run still sends is dropped
  ClearPendingViewUpdates();
  session_ = std::move(session);
  session_folder_ = folder;
  setWindowTitle(QString("Perch — %1").arg(QFileInfo(folder).fileName()));
  cache_.Clear();
  processed_ = 0;
  current_options_from_ = 0;
  field_.reset();
  site_.reset();
  last_result_.reset();
  undo_stack_->clear();
  interest_m_ = session_->mission.interest_point_m;
  // The session's vehicle and mission suggestions over the defaults (the precedence rule); a
  // saved workspace's options replace them below.
  parameters_panel_->SetDefaults(OptionsForSession(*session_));
  parameters_panel_->SetOptions(OptionsForSession(*session_));
  parameters_panel_->Apply();
  scene_view_->ClearCloud();
  scene_view_->ShowField(std::make_shared<FieldSnapshot>());
  scene_view_->ShowInterestPoint(interest_m_);
  UpdateSitePanel();

  std::vector<std::array<double, 3>> centres;
  std::vector<double> times;
  for (const Frame& f : session_->frames) {
    const Eigen::Vector3d& c = f.world_from_camera.translation;
    centres.push_back({c.x(), c.y(), c.z()});
    times.push_back(f.timestamp_s);
  }
  scene_view_->ShowFlightPath(centres);
  timeline_->SetFrameTimes(times);  // shows frame 0
  notes_->clear();
  applying_workspace_ = false;
  dirty_ = false;
  RestoreWorkspaceFor(folder);
  QSettings settings;
  QStringList recent = settings.value("recentSessions").toStringList();
  recent.removeAll(folder);
  recent.prepend(folder);
  while (recent.size() > kMaxRecentSessions) recent.removeLast();
  settings.setValue("recentSessions", recent);
  UpdateRecentMenu();
  PERCH_LOG(kInfo, "gui") << "opened " << folder.toStdString() << ": " << session_->frames.size()
                          << " frames, " << session_->camera.width << "x" << session_->camera.height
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

// Runs `perch simulate` (the CLI beside this program) in the background and opens what it made.
void MainWindow::NewSimulatedSession() {
  bool ok = false;
  const QString scenario = QInputDialog::getItem(this, tr("New simulated session"), tr("Scenario:"),
                                                 {"building", "box", "rooftop"}, 0, false, &ok);
  if (!ok) return;
  const double altitude = QInputDialog::getDouble(this, tr("New simulated session"), tr("Altitude (m, 0: the scenario's):"),
                                                  0, 0, 100, 2, &ok);
  if (!ok) return;
  const int seed = QInputDialog::getInt(this, tr("New simulated session"), tr("Seed:"), 1, 0, 1 << 30, 1, &ok);
  if (!ok) return;
  const QString out = QFileDialog::getExistingDirectory(this, tr("Folder for the new session"));
  if (out.isEmpty()) return;
  const QString folder = out + "/" + scenario + (altitude > 0 ? QString("-%1").arg(altitude) : QString());
  QStringList args{"simulate", scenario, "--out", folder, "--seed", QString::number(seed)};
  if (altitude > 0) args << "--altitude" << QString::number(altitude);
  RunCliThenOpen(args, folder, tr("simulating %1").arg(scenario));
}

// File > Import: a EuRoC mav0 folder or a folder of geotagged photos, through `perch import`.
void MainWindow::ImportSession() {
  bool ok = false;
  const QString format = QInputDialog::getItem(this, tr("Import a flight"), tr("Format:"),
                                               {"euroc", "images"}, 0, false, &ok);
  if (!ok) return;
  const QString source = QFileDialog::getExistingDirectory(
      this, format == "euroc" ? tr("The EuRoC mav0 folder") : tr("The folder of photos"));
  if (source.isEmpty()) return;
  const QString out = QFileDialog::getExistingDirectory(this, tr("Folder for the new session"));
  if (out.isEmpty()) return;
  const QString folder = out + "/" + QFileInfo(source).fileName() + "-session";
  RunCliThenOpen({"import", format, source, "--out", folder}, folder, tr("importing %1").arg(source));
}

// Runs the CLI beside this program in the background (the GUI stays live) and opens the
// session it wrote; its own error message is shown when it fails.
void MainWindow::RunCliThenOpen(const QStringList& args, const QString& folder, const QString& stage) {
  auto* process = new QProcess(this);
  process->setProgram(QCoreApplication::applicationDirPath() + "/perch");
  process->setArguments(args);
  ShowProgress(0, stage);
  connect(process, &QProcess::finished, this, [this, process, folder](int code, QProcess::ExitStatus status) {
    ShowProgress(-1, {});
    const QString errors = QString::fromUtf8(process->readAllStandardError());
    const QString command = process->arguments().join(' ');
    process->deleteLater();
    if (status != QProcess::NormalExit || code != 0) {
      QMessageBox::warning(this, tr("perch failed"), tr("perch %1 failed:\n%2").arg(command, errors));
      return;
    }
    OpenSessionReporting(folder);
  });
  connect(process, &QProcess::errorOccurred, this, [this, process](QProcess::ProcessError) {
    ShowProgress(-1, {});
    QMessageBox::warning(this, tr("perch failed"), tr("cannot run %1: %2").arg(process->program(), process->errorString()));
  });
  process->start();
}

bool MainWindow::StartReplay(int first_frame) {
  if (!session_) return false;
  CancelReplay();
  // Only from a frame the earlier runs reached: the ones before it must have their results.
  first_frame = std::max(0, std::min({first_frame, processed_, static_cast<int>(session_->frames.size()) - 1}));
  RunRequest request;
  request.session = *session_;
  request.options = parameters_panel_->applied();
  request.options.mission.interest_point_m = interest_m_;
  request.options.mission.first_frame = first_frame;
  request.generation = ++generation_;
  cancel_ = CancelToken();
  request.cancel = cancel_;
  running_ = true;
  processed_ = first_frame;
  current_options_from_ = first_frame;
  cache_.EraseFrom(first_frame);  // no stale maps when the analyst scrubs ahead of the new run
  ClearPendingViewUpdates();
  timeline_->SetProcessedFrames(first_frame);
  cancel_button_->show();
  scene_view_->SetReplayRunning(true);
  ShowProgress(0, tr("starting"));
  QMetaObject::invokeMethod(worker_, [worker = worker_, request] { worker->Run(request); }, Qt::QueuedConnection);
  return true;
}

void MainWindow::ClearPendingViewUpdates() {
  display_target_ = -1;
  pending_camera_.reset();
  pending_progress_.reset();
  pending_field_.reset();
  pending_scenes_.clear();
  pending_result_.reset();
}

void MainWindow::CancelReplay() {
  cancel_.Cancel();
}

void MainWindow::OnFrameProcessed(int generation, std::shared_ptr<const FrameRecord> record) {
  if (generation != generation_) return;
  const int index = record->index;
  // Following the run: a timeline at the frontier moves on with it; one the analyst moved
  // elsewhere stays where it is (unless the run replaced the frame it shows).
  const bool following =
      display_target_ >= 0 || (timeline_->current_frame() >= processed_ - 1 && !timeline_->playing());
  cache_.Insert(std::move(record));
  processed_ = std::max(processed_, index + 1);
  ScheduleViewUpdate();  // the timeline (and the views, when they follow) learn of it on the tick
  if (following || index == timeline_->current_frame()) display_target_ = index;
}

void MainWindow::OnField(int generation, std::shared_ptr<const FieldSnapshot> field) {
  if (generation != generation_) return;
  pending_field_ = std::move(field);  // only the newest matters
  ScheduleViewUpdate();
}

void MainWindow::OnScene(int generation, std::shared_ptr<const SceneSnapshot> scene) {
  if (generation != generation_) return;
  pending_scenes_.push_back(std::move(scene));  // each adds points: all are shown, in order
  ScheduleViewUpdate();
}

void MainWindow::OnProgress(int generation, double fraction, const QString& stage, double eta_s) {
  if (generation != generation_) return;
  const QString eta = eta_s >= 0 ? tr(" · %1 s left").arg(static_cast<int>(std::lround(eta_s))) : QString();
  pending_progress_ = std::make_pair(fraction, stage + eta);  // shown on the tick
  ScheduleViewUpdate();
}

void MainWindow::OnFinished(std::shared_ptr<const RunOutcome> result) {
  if (result->generation != generation_) return;
  pending_result_ = std::move(result);
  ScheduleViewUpdate();  // announced once the views have caught up
}

// The views are updated on a timer, one piece of work per tick (a frame, the field, or one
// scene update): results come in bursts (tens of pairless frames in a few ms; the field, the
// cloud and the end together), and drawing them all at once would keep the event loop from
// everything else for 100s of ms. Between ticks the window repaints and handles input.
void MainWindow::ScheduleViewUpdate() {
  if (!display_timer_->isActive()) display_timer_->start();
}

void MainWindow::UpdateViewsOnce() {
  // The cheap updates ride along with whatever else this tick draws: one repaint for all.
  if (timeline_->processed_frames() != processed_) timeline_->SetProcessedFrames(processed_);
  if (pending_progress_) {
    const auto [fraction, stage] = *std::exchange(pending_progress_, std::nullopt);
    if (running_) ShowProgress(fraction, stage);
  }
  if (pending_field_) {
    field_ = std::move(pending_field_);
    scene_view_->ShowField(field_);
    ChooseSiteAgain();
  } else if (!pending_scenes_.empty()) {
    std::shared_ptr<const SceneSnapshot> scene = std::move(pending_scenes_.front());
    pending_scenes_.pop_front();
    const bool first = scene_view_->cloud_points() == 0 && scene && !scene->points.empty();
    scene_view_->ShowScene(std::move(scene));
    if (first) scene_view_->FitAll();
  } else if (display_target_ >= 0) {
    const int target = std::exchange(display_target_, -1);
    if (target != timeline_->current_frame()) {
      timeline_->SetCurrentFrame(target);
    } else {
      ShowFrame(target);
    }
  } else if (pending_camera_) {
    const PendingCamera c = *std::exchange(pending_camera_, std::nullopt);
    scene_view_->ShowCamera(c.world_from_camera, c.focal_px, c.width, c.height);
  } else if (pending_result_) {
    FinishRun(std::move(pending_result_));
  }
  if (pending_field_ || !pending_scenes_.empty() || display_target_ >= 0 || pending_camera_ || pending_result_) {
    ScheduleViewUpdate();
  }
}

void MainWindow::FinishRun(std::shared_ptr<const RunOutcome> result) {
  running_ = false;
  last_result_ = result;
  cancel_button_->hide();
  scene_view_->SetReplayRunning(false);
  if (!scene_view_->camera_moved()) scene_view_->FitAll();  // the whole reconstruction, unless the analyst chose a view
  ShowProgress(-1, {});
  if (result->cancelled) {
    stage_label_->setText(tr("Replay cancelled: %1 of %2 frames processed").arg(processed_).arg(timeline_->frame_count()));
  } else if (!result->ok) {
    stage_label_->setText(tr("Replay failed: %1").arg(result->message));
    PERCH_LOG(kError, "gui") << result->message.toStdString();
  } else {
    const RunReport& r = result->report;
    const QString from = r.first_frame > 0 ? tr(" from frame %1 on (the earlier frames keep their results)").arg(r.first_frame + 1) : QString();
    stage_label_->setText(tr("Replayed%1: %2 stereo pairs of %3 frames, %4 candidate sites")
                              .arg(from).arg(r.stereo.pairs_used).arg(r.stereo.frames).arg(r.field.candidates.size()));
  }
  emit ReplayFinished(result->ok);
}

void MainWindow::ShowFrame(int index) {
  if (!session_ || index < 0 || index >= static_cast<int>(session_->frames.size())) return;
  const std::shared_ptr<const FrameRecord> record = cache_.Find(index);
  cv::Mat grey;
  if (record && record->has_pair) {
    grey = record->image;
    pending_camera_ = PendingCamera{record->world_from_camera, record->focal_px, grey.cols, grey.rows};
  } else {
    // No maps for this frame (no pair, or not processed yet): the raw image, decoded now.
    const Frame& frame = session_->frames[index];
    const Status s = DecodeImage(session_folder_.toStdString() + "/" + frame.image, true, &grey);
    if (!s.ok()) {
      PERCH_LOG(kWarning, "gui") << s.message();
    }
    pending_camera_ =
        PendingCamera{frame.world_from_camera, session_->camera.fx, session_->camera.width, session_->camera.height};
  }
  image_view_->ShowFrame(grey, record);
  ScheduleViewUpdate();  // the frustum on the next tick: the two views then repaint apart
  // What the frame holds, until the cursor asks about a pixel.
  const QString earlier = record && index < current_options_from_ ? tr(" (processed with earlier parameters)") : QString();
  if (!record) {
    inspector_->setText(tr("Frame %1 is not processed yet").arg(index + 1));
  } else if (!record->has_pair) {
    inspector_->setText(tr("Frame %1%2: no stereo pair: %3").arg(index + 1).arg(earlier, QString::fromStdString(record->reject_reason)));
  } else {
    inspector_->setText(tr("Frame %1%2, paired with frame %3; %4 — hover to inspect a pixel")
                            .arg(index + 1)
                            .arg(earlier)
                            .arg(record->reference + 1)
                            .arg(record->has_best ? tr("best confidence %1").arg(record->best_confidence, 0, 'f', 2)
                                                  : tr("no safe pixel")));
  }
}

void MainWindow::PlaceInterestPoint(const Eigen::Vector3d& point_m) {
  undo_stack_->push(new InterestPointCommand(this, interest_m_, point_m));
}

void MainWindow::SetInterestPointNow(const std::optional<Eigen::Vector3d>& point_m) {
  interest_m_ = point_m;
  parameters_panel_->SetInterestPoint(point_m);
  scene_view_->ShowInterestPoint(interest_m_);
  ChooseSiteAgain();
}

// The site for the current interest point on the latest field, by the engine's rule.
void MainWindow::ChooseSiteAgain() {
  site_ = field_ ? SelectSite(field_->candidates, interest_m_, field_->cell_m) : std::nullopt;
  scene_view_->ShowSite(site_);
  UpdateSitePanel();
}

void MainWindow::BuildLayersDock() {
  auto* panel = new QWidget(this);
  auto* layout = new QVBoxLayout(panel);
  auto* list = new QListWidget(panel);
  list->setObjectName("layerList");
  for (int i = 0; i < kSceneLayerCount; ++i) {
    const auto layer = static_cast<SceneLayer>(i);
    auto* item = new QListWidgetItem(tr(SceneLayerName(layer)), list);
    item->setFlags(item->flags() | Qt::ItemIsUserCheckable);
    item->setCheckState(scene_view_->layer_visible(layer) ? Qt::Checked : Qt::Unchecked);
    item->setData(Qt::UserRole, i);
  }
  connect(list, &QListWidget::itemChanged, this, [this](QListWidgetItem* item) {
    scene_view_->SetLayerVisible(static_cast<SceneLayer>(item->data(Qt::UserRole).toInt()),
                                 item->checkState() == Qt::Checked);
  });
  layout->addWidget(list, 1);
  auto* form = new QFormLayout;
  auto* colouring = new QComboBox(panel);
  colouring->setObjectName("cloudColouring");
  colouring->addItems({tr("Height"), tr("Intensity")});
  connect(colouring, &QComboBox::currentIndexChanged, this, [this](int i) {
    scene_view_->SetCloudColouring(i == 0 ? VtkView::CloudColouring::kHeight : VtkView::CloudColouring::kIntensity);
  });
  form->addRow(tr("Cloud colour"), colouring);
  auto* point_size = new QDoubleSpinBox(panel);
  point_size->setObjectName("pointSize");
  point_size->setRange(1, 10);
  point_size->setValue(2);
  point_size->setSuffix(" px");
  connect(point_size, &QDoubleSpinBox::valueChanged, scene_view_, &VtkView::SetPointSize);
  form->addRow(tr("Point size"), point_size);
  auto* floor = new QDoubleSpinBox(panel);
  floor->setObjectName("fieldFloor");
  floor->setRange(0, 1);
  floor->setSingleStep(0.05);
  floor->setValue(0.05);
  floor->setToolTip(tr("Field cells under this confidence are not drawn, so the cloud shows there (0: all)"));
  connect(floor, &QDoubleSpinBox::valueChanged, scene_view_, &VtkView::SetFieldFloor);
  form->addRow(tr("Hide field below"), floor);
  layout->addLayout(form);
  layers_dock_ = new QDockWidget(tr("Layers"), this);
  layers_dock_->setObjectName("layersDock");
  layers_dock_->setWidget(panel);
  addDockWidget(Qt::RightDockWidgetArea, layers_dock_);
}

void MainWindow::BuildSiteDock() {
  auto* panel = new QWidget(this);
  auto* layout = new QVBoxLayout(panel);
  auto* form = new QFormLayout;
  const char* axes[3] = {"x (east)", "y (north)", "z (up)"};
  for (int k = 0; k < 3; ++k) {
    interest_box_[k] = new QDoubleSpinBox(panel);
    interest_box_[k]->setObjectName(QString("interest%1").arg("xyz"[k]));
    interest_box_[k]->setRange(-10000, 10000);
    interest_box_[k]->setDecimals(2);
    interest_box_[k]->setSuffix(" m");
    form->addRow(tr(axes[k]), interest_box_[k]);
  }
  layout->addWidget(new QLabel(tr("<b>Interest point</b> — click the scene, or type:"), panel));
  layout->addLayout(form);
  auto* set = new QPushButton(tr("Set interest point"), panel);
  set->setObjectName("setInterest");
  connect(set, &QPushButton::clicked, this, [this] {
    PlaceInterestPoint(Eigen::Vector3d(interest_box_[0]->value(), interest_box_[1]->value(), interest_box_[2]->value()));
  });
  layout->addWidget(set);
  site_label_ = new QLabel(panel);
  site_label_->setObjectName("siteLabel");
  site_label_->setWordWrap(true);
  site_label_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  layout->addWidget(site_label_);
  layout->addStretch(1);
  site_dock_ = new QDockWidget(tr("Landing site"), this);
  site_dock_->setObjectName("siteDock");
  site_dock_->setWidget(panel);
  addDockWidget(Qt::RightDockWidgetArea, site_dock_);
}

void MainWindow::UpdateSitePanel() {
  if (!site_label_) return;
  if (interest_m_) {
    for (int k = 0; k < 3; ++k) {
      const QSignalBlocker block(interest_box_[k]);
      interest_box_[k]->setValue((*interest_m_)[k]);
    }
  }
  if (!site_) {
    site_label_->setText(field_ ? tr("No candidate site in the field yet.") : tr("No confidence field yet."));
    return;
  }
  const Eigen::Vector3d& p = site_->cell.position_m;
  site_label_->setText(tr("<b>Site</b> (%1, %2, %3) m<br>confidence %4, support %5<br>%6 m from the interest point"
                          "<br>%7 candidates")
                           .arg(p.x(), 0, 'f', 2).arg(p.y(), 0, 'f', 2).arg(p.z(), 0, 'f', 2)
                           .arg(site_->cell.confidence, 0, 'f', 2).arg(site_->cell.support, 0, 'f', 0)
                           .arg(site_->distance_to_interest_m, 0, 'f', 2)
                           .arg(field_ ? field_->candidates.size() : 0));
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
  for (QDockWidget* dock : {image_dock_, parameters_dock_, layers_dock_, site_dock_, notes_dock_, log_dock_}) {
    dock->show();
  }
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
  if (dirty_ && session_ && persist_layout_) {
    switch (close_prompt_()) {
      case CloseAnswer::kCancel:
        event->ignore();
        return;
      case CloseAnswer::kSave:
        if (!SaveWorkspaceNow()) {
          event->ignore();  // the message said why; nothing is lost
          return;
        }
        break;
      case CloseAnswer::kDiscard:
        QFile::remove(AutosavePath(session_folder_));
        dirty_ = false;
        break;
    }
  }
  if (persist_layout_) SaveLayout();
  event->accept();
}

Workspace MainWindow::CurrentWorkspace() const {
  Workspace w;
  w.interest_point_m = interest_m_;
  w.options = parameters_panel_->applied();
  w.window_state = saveState(kLayoutVersion);
  w.current_frame = timeline_->current_frame();
  w.notes = notes_->toPlainText();
  return w;
}

void MainWindow::ApplyWorkspace(const Workspace& w) {
  applying_workspace_ = true;
  parameters_panel_->SetOptions(w.options);
  parameters_panel_->Apply();
  notes_->setPlainText(w.notes);
  if (!w.window_state.isEmpty() && persist_layout_) restoreState(w.window_state, kLayoutVersion);
  applying_workspace_ = false;
  SetInterestPointNow(w.interest_point_m ? w.interest_point_m : session_->mission.interest_point_m);
  timeline_->SetCurrentFrame(w.current_frame);
}

// The saved workspace, or a newer autosave the analyst chooses to recover.
void MainWindow::RestoreWorkspaceFor(const QString& folder) {
  const QString saved = WorkspacePath(folder), autosave = AutosavePath(folder);
  Workspace w;
  const QFileInfo autosave_info(autosave);
  if (autosave_info.exists() && recovery_prompt_) {
    if (recovery_prompt_(autosave_info.lastModified().toString(Qt::ISODate))) {
      const Status s = LoadWorkspace(autosave, &w);
      if (s.ok()) {
        ApplyWorkspace(w);
        MarkDirty();  // recovered, not saved yet
        PERCH_LOG(kInfo, "gui") << "recovered the workspace from " << autosave.toStdString();
        return;
      }
      PERCH_LOG(kWarning, "gui") << s.message() << " (left in place)";
    } else {
      QFile::remove(autosave);
    }
  }
  if (!QFileInfo::exists(saved)) return;
  const Status s = LoadWorkspace(saved, &w);
  if (!s.ok()) {
    PERCH_LOG(kWarning, "gui") << s.message() << " (not applied; saving the workspace will replace it)";
    return;
  }
  ApplyWorkspace(w);
}

void MainWindow::MarkDirty() {
  if (!session_ || applying_workspace_) return;
  dirty_ = true;
  autosave_timer_->start();  // restarts: one write after a burst of edits
}

void MainWindow::Autosave() {
  if (!dirty_ || !session_) return;
  const Status s = SaveWorkspace(AutosavePath(session_folder_), CurrentWorkspace());
  if (!s.ok()) {
    PERCH_LOG(kWarning, "gui") << "autosave: " << s.message();
  }
}

bool MainWindow::SaveWorkspaceNow() {
  if (!session_) return false;
  const Status s = SaveWorkspace(WorkspacePath(session_folder_), CurrentWorkspace());
  if (!s.ok()) {
    QMessageBox::warning(this, tr("Workspace not saved"), QString::fromStdString(s.message()));
    return false;
  }
  autosave_timer_->stop();
  QFile::remove(AutosavePath(session_folder_));
  dirty_ = false;
  stage_label_->setText(tr("Workspace saved to %1").arg(WorkspacePath(session_folder_)));
  return true;
}

void MainWindow::ShowAbout() {
  QMessageBox::about(
      this, tr("About Perch"),
      tr("<h3>Perch %1</h3><p>A ground station for vision-based rooftop landing of micro air "
         "vehicles: dense motion stereo from one down-looking camera, landing maps, a "
         "Gaussian-process field of landing confidence and information-aware landing "
         "trajectories.</p>")
          .arg(kVersion));
}

void MainWindow::ShowShortcuts() {
  QString rows;
  for (QAction* menu_action : menuBar()->actions()) {
    for (QAction* a : menu_action->menu()->actions()) {
      if (a->shortcut().isEmpty()) continue;
      rows += QString("<tr><td>%1</td><td>&nbsp;&nbsp;%2</td></tr>")
                  .arg(a->text().remove('&'), a->shortcut().toString(QKeySequence::NativeText));
    }
  }
  rows += tr("<tr><td>3D view: orbit / pan / zoom</td><td>&nbsp;&nbsp;left drag / middle drag or "
             "Shift+left / wheel or right drag</td></tr>");
  QMessageBox::information(this, tr("Keyboard Shortcuts"), QString("<table>%1</table>").arg(rows));
}

}  // namespace perch::ui
