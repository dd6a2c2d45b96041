// Perch's main window: the 3D scene in the centre; docks for the camera image, the parameters and
// the log; a status bar with the engine's progress. Layout and geometry are kept between runs.
//
//   perch::ui::MainWindow window;
//   window.show();
#pragma once

#include <QMainWindow>

class QLabel;
class QProgressBar;
class QDockWidget;

namespace perch::ui {

class VtkView;
class ImageView;
class LogPanel;
class ParametersPanel;

class MainWindow : public QMainWindow {
  Q_OBJECT

 public:
  // `persist_layout`: restore the dock layout and geometry from QSettings now and save them on
  // close. Off for --screenshot, so documentation pictures do not depend on a user's layout.
  explicit MainWindow(bool persist_layout = true, QWidget* parent = nullptr);
  ~MainWindow() override;

  VtkView* scene_view() const { return scene_view_; }
  ImageView* image_view() const { return image_view_; }
  LogPanel* log_panel() const { return log_panel_; }
  ParametersPanel* parameters_panel() const { return parameters_panel_; }
  // The folder of the open session; empty when none is open.
  const QString& session_folder() const { return session_folder_; }

  // Validates and opens a session folder: the first frame in the image dock, the flown path in
  // the scene. On failure the previous session stays open and `problems` lists the validator's
  // messages (one per line).
  bool OpenSession(const QString& folder, QString* problems);

 public slots:
  // `fraction` in [0, 1] of the current run, or negative when idle (hides the bar).
  void ShowProgress(double fraction, const QString& stage);
  void ResetLayout();

 protected:
  void closeEvent(QCloseEvent* event) override;

 private:
  void BuildDocks();
  void BuildMenus();
  void BuildStatusBar();
  void SaveLayout() const;
  void RestoreLayout();
  void ShowAbout();
  void ShowShortcuts();
  void OpenSessionDialog();

  bool persist_layout_;
  QByteArray default_state_;  // the layout before any restore, for View > Reset Layout
  VtkView* scene_view_ = nullptr;
  ImageView* image_view_ = nullptr;
  LogPanel* log_panel_ = nullptr;
  ParametersPanel* parameters_panel_ = nullptr;
  QDockWidget* image_dock_ = nullptr;
  QDockWidget* parameters_dock_ = nullptr;
  QDockWidget* log_dock_ = nullptr;
  QLabel* stage_label_ = nullptr;
  QProgressBar* progress_ = nullptr;
  QString session_folder_;
};

}  // namespace perch::ui
