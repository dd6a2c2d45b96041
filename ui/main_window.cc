#include "ui/main_window.h"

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
#include <QStatusBar>

#include <QFileDialog>
#include <QFileInfo>

#include "engine/core/log.h"
#include "engine/session/image_io.h"
#include "engine/session/session.h"
#include "engine/core/version.h"
#include "ui/image_view.h"
#include "ui/log_panel.h"
#include "ui/parameters_panel.h"
#include "ui/vtk_view.h"

// perch.qrc is compiled into the static perch_ui library, whose resource initialiser the linker
// drops unless something refers to it: Q_INIT_RESOURCE must run outside any namespace.
static void InitPerchResources() { Q_INIT_RESOURCE(perch); }

namespace perch::ui {
namespace {
// Bump when the docks change so an old saved layout is not applied to a new set of docks.
constexpr int kLayoutVersion = 1;
}  // namespace

MainWindow::MainWindow(bool persist_layout, QWidget* parent)
    : QMainWindow(parent), persist_layout_(persist_layout) {
  InitPerchResources();
  setObjectName("mainWindow");
  setWindowTitle("Perch");
  setWindowIcon(QIcon(":/perch/perch.svg"));
  setDockOptions(QMainWindow::AnimatedDocks | QMainWindow::AllowTabbedDocks);

  scene_view_ = new VtkView(this);
  setCentralWidget(scene_view_);
  BuildDocks();
  BuildMenus();
  BuildStatusBar();
  resize(1440, 900);
  default_state_ = saveState(kLayoutVersion);
  if (persist_layout_) RestoreLayout();

  connect(parameters_panel_, &ParametersPanel::OptionsApplied, this,
          [](const PipelineOptions& options) {
            if (auto level = ParseLogLevel(options.run.log_level)) SetLogLevel(*level);
          });
  PERCH_LOG(kInfo, "gui") << "Perch " << kVersion << " ready";
}

MainWindow::~MainWindow() = default;

void MainWindow::BuildDocks() {
  image_view_ = new ImageView(this);
  image_dock_ = new QDockWidget(tr("Image"), this);
  image_dock_->setObjectName("imageDock");
  image_dock_->setWidget(image_view_);
  addDockWidget(Qt::LeftDockWidgetArea, image_dock_);

  parameters_panel_ = new ParametersPanel(this);
  parameters_dock_ = new QDockWidget(tr("Parameters"), this);
  parameters_dock_->setObjectName("parametersDock");
  parameters_dock_->setWidget(parameters_panel_);
  addDockWidget(Qt::RightDockWidgetArea, parameters_dock_);

  log_panel_ = new LogPanel(this);
  log_dock_ = new QDockWidget(tr("Log"), this);
  log_dock_->setObjectName("logDock");
  log_dock_->setWidget(log_panel_);
  addDockWidget(Qt::BottomDockWidgetArea, log_dock_);

  resizeDocks({image_dock_, parameters_dock_}, {420, 320}, Qt::Horizontal);
  resizeDocks({log_dock_}, {170}, Qt::Vertical);
}

void MainWindow::BuildMenus() {
  QMenu* file = menuBar()->addMenu(tr("&File"));
  QAction* open = file->addAction(tr("&Open Session…"), this, &MainWindow::OpenSessionDialog);
  open->setShortcut(QKeySequence::Open);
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

  QMenu* view = menuBar()->addMenu(tr("&View"));
  QAction* reset_view = view->addAction(tr("&Reset 3D View"), scene_view_, &VtkView::ResetView);
  reset_view->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_0));
  QAction* top_view = view->addAction(tr("&Top-down View"), scene_view_, &VtkView::TopView);
  top_view->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_T));
  QAction* fit_image = view->addAction(tr("&Fit Image"), image_view_, &ImageView::FitToView);
  fit_image->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_F));
  view->addSeparator();
  for (QDockWidget* dock : {image_dock_, parameters_dock_, log_dock_}) {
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
  statusBar()->addWidget(stage_label_, 1);
  statusBar()->addPermanentWidget(progress_);
}

bool MainWindow::OpenSession(const QString& folder, QString* problems) {
  ValidationReport report;
  LoadOptions options;  // headers and structure: frames are decoded as they are shown
  const std::optional<Session> session = LoadSession(folder.toStdString(), &report, options);
  QStringList lines;
  for (const Problem& p : report.problems) lines << QString::fromStdString(p.ToString());
  if (problems) *problems = lines.join('\n');
  if (!session) {
    PERCH_LOG(kError, "gui") << folder.toStdString() << ": not opened (" << report.errors() << " errors)";
    return false;
  }
  for (const QString& warning : lines) PERCH_LOG(kWarning, "gui") << warning.toStdString();
  session_folder_ = folder;
  setWindowTitle(QString("Perch — %1").arg(QFileInfo(folder).fileName()));

  std::vector<std::array<double, 3>> centres;
  for (const Frame& f : session->frames) {
    const Eigen::Vector3d& c = f.world_from_camera.translation;
    centres.push_back({c.x(), c.y(), c.z()});
  }
  scene_view_->ShowFlightPath(centres);
  cv::Mat first;
  const Status s = DecodeImage(folder.toStdString() + "/" + session->frames.front().image, true, &first);
  if (s.ok()) {
    image_view_->SetImage(QImage(first.data, first.cols, first.rows, static_cast<int>(first.step),
                                 QImage::Format_Grayscale8).copy());
  } else {
    PERCH_LOG(kWarning, "gui") << s.message();
  }
  PERCH_LOG(kInfo, "gui") << "opened " << folder.toStdString() << ": " << session->frames.size()
                          << " frames, " << session->camera.width << "x" << session->camera.height
                          << (session->ground_truth ? ", with ground truth" : "");
  return true;
}

void MainWindow::OpenSessionDialog() {
  const QString folder = QFileDialog::getExistingDirectory(this, tr("Open flight session"));
  if (folder.isEmpty()) return;
  QString problems;
  if (!OpenSession(folder, &problems)) {
    QMessageBox box(QMessageBox::Warning, tr("Not a valid session"),
                    tr("%1 cannot be opened. The session stays as it was.").arg(folder),
                    QMessageBox::Ok, this);
    box.setDetailedText(problems);
    box.exec();
  }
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
  for (QDockWidget* dock : {image_dock_, parameters_dock_, log_dock_}) dock->show();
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
  if (persist_layout_) SaveLayout();
  event->accept();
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
