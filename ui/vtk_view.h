// The 3D scene view: VTK rendering inside a QOpenGLWidget through vtkGenericOpenGLRenderWindow.
// Debian's VTK Qt modules are Qt 5 builds, so the Qt 6 bridge is written here (design.md,
// platform facts). VTK headers stay in the .cc: they are slow to compile.
//
// Mouse: left drag orbits, middle drag (or Shift + left) pans, right drag or the wheel zooms.
//
//   auto* view = new VtkView(parent);
//   connect(view, &VtkView::FrameRendered, ...);  // after every repaint
//   view->ResetView();
#pragma once

#include <array>
#include <memory>
#include <vector>

#include <QOpenGLWidget>

namespace perch::ui {

class VtkView : public QOpenGLWidget {
  Q_OBJECT

 public:
  explicit VtkView(QWidget* parent = nullptr);
  ~VtkView() override;

  // An oblique view of the ground grid from the south-east, as a first look at a scene.
  void ResetView();
  // Looking straight down with north up: the analyst's map view.
  void TopView();
  // Number of completed renders; 0 until the first frame is on screen.
  int frames_rendered() const;
  // The flown path of the camera (world frame, metres) as a line with a dot per frame; empty
  // clears it. Frames the view on it.
  void ShowFlightPath(const std::vector<std::array<double, 3>>& camera_centres_m);
  // Frames every visible layer (the grid stays out of the bounds: it is only a reference).
  void FitAll();

 signals:
  void FrameRendered();

 protected:
  void initializeGL() override;
  void resizeGL(int width, int height) override;
  void paintGL() override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;

 private:
  void SetEventPosition(const QPointF& position, Qt::KeyboardModifiers modifiers);
  void ForwardMouse(QMouseEvent* event, bool press);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace perch::ui
