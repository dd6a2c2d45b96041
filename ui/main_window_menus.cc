// MainWindow's menus, and the two dialogs only they open (the shortcuts, About): what the
// analyst can ask of the window, kept apart from how the window is put together.
#include <QAction>
#include <QActionGroup>
#include <QDockWidget>
#include <QInputDialog>
#include <QKeySequence>
#include <QMenuBar>
#include <QMessageBox>
#include <QUndoStack>

#include "engine/core/version.h"
#include "ui/image_dock.h"
#include "ui/image_view.h"
#include "ui/main_window.h"
#include "ui/parameters_panel.h"
#include "ui/session_dialogs.h"
#include "ui/theme.h"
#include "ui/timeline.h"
#include "ui/vtk_view.h"
#include "ui/workspace_controller.h"

namespace perch::ui {

void MainWindow::BuildMenus() {
  QMenu* file = menuBar()->addMenu(tr("&File"));
  file->addAction(tr("&Open Session…"), this, &MainWindow::OpenSessionDialog)->setShortcut(QKeySequence::Open);
  recent_menu_ = file->addMenu(tr("Open &Recent"));
  UpdateRecentMenu();
  file->addAction(tr("&New Simulated Session…"), this, [this] {
    if (auto job = AskForSimulatedSession(this)) StartSessionJob(*job);
  });
  file->addAction(tr("&Import…"), this, [this] {
    if (auto job = AskForImport(this)) StartSessionJob(*job);
  });
  file->addSeparator();
  file->addAction(tr("Save &Workspace"), this, &MainWindow::SaveWorkspaceNow)->setShortcut(QKeySequence::Save);
  file->addAction(tr("Save R&un…"), this, &MainWindow::SaveRunDialog)->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_E));
  file->addAction(tr("E&xport Plan…"), this, [this] {
    QString error;
    if (!OpenExportDialog(&error)) QMessageBox::information(this, tr("Export"), error);
  })->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_E));
  file->addAction(tr("Save 3D &View as PNG…"), this, &MainWindow::SaveSceneImageDialog)
      ->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_P));
  file->addAction(tr("Save &Fig. 5 Chart…"), this, &MainWindow::SaveChartDialog);
  file->addAction(tr("&Replay"), this, [this] { StartReplay(); })->setShortcut(QKeySequence(Qt::Key_F5));
  file->addAction(tr("&Cancel"), this, &MainWindow::CancelReplay)->setShortcut(QKeySequence(Qt::Key_Escape));
  file->addSeparator();
  file->addAction(tr("&Load Options…"), parameters_panel_, &ParametersPanel::LoadFromFile)
      ->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_L));
  file->addAction(tr("&Save Options As…"), parameters_panel_, &ParametersPanel::SaveToFile)
      ->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_S));
  file->addSeparator();
  file->addAction(tr("&Quit"), this, &QWidget::close)->setShortcut(QKeySequence::Quit);

  QMenu* edit = menuBar()->addMenu(tr("&Edit"));
  QAction* undo = workspace_->undo_stack()->createUndoAction(this, tr("&Undo"));
  undo->setShortcut(QKeySequence::Undo);
  QAction* redo = workspace_->undo_stack()->createRedoAction(this, tr("&Redo"));
  redo->setShortcut(QKeySequence::Redo);
  edit->addAction(undo);
  edit->addAction(redo);

  QMenu* flight = menuBar()->addMenu(tr("F&light"));
  flight->addAction(tr("&Fly…"), this, &MainWindow::FlyDialog)->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_F));

  QMenu* playback = menuBar()->addMenu(tr("&Playback"));
  playback->addAction(tr("&Play / Pause"), timeline_, &Timeline::TogglePlay)->setShortcut(QKeySequence(Qt::Key_Space));
  playback->addAction(tr("Frame &Back"), timeline_, &Timeline::StepBack)->setShortcut(QKeySequence(Qt::Key_Comma));
  playback->addAction(tr("Frame &Forward"), timeline_, &Timeline::StepForward)->setShortcut(QKeySequence(Qt::Key_Period));
  playback->addAction(tr("&Jump to Time…"), this, [this] {
    bool ok = false;
    const double t = QInputDialog::getDouble(this, tr("Jump to time"), tr("Flight time (s):"), 0, 0, 1e6, 2, &ok);
    if (ok) timeline_->JumpToTime(t);
  })->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_J));

  QMenu* view = menuBar()->addMenu(tr("&View"));
  view->addAction(tr("&Reset 3D View"), scene_view_, &VtkView::ResetView)->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_0));
  view->addAction(tr("&Top-down View"), scene_view_, &VtkView::TopView)->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_T));
  view->addAction(tr("&Fit Image"), image_dock_->view(), &ImageView::FitToView)->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_F));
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
  view->addAction(tr("Fit &All"), scene_view_, &VtkView::FitAll)->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_A));
  view->addSeparator();
  for (QDockWidget* dock : docks_) view->addAction(dock->toggleViewAction());
  view->addSeparator();
  view->addAction(tr("Reset &Layout"), this, &MainWindow::ResetLayout);

  QMenu* help = menuBar()->addMenu(tr("&Help"));
  help->addAction(tr("&Keyboard Shortcuts"), this, &MainWindow::ShowShortcuts)->setShortcut(QKeySequence::HelpContents);
  help->addAction(tr("&About Perch"), this, &MainWindow::ShowAbout);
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
