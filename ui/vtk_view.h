// The 3D scene view: the Qt-VTK bridge. VTK renders through vtkGenericOpenGLRenderWindow into a
// native OpenGL window (a QOpenGLWindow) that the widget holds in a window container; Debian's
// VTK Qt modules are Qt 5 builds, so the Qt 6 bridge is written here (design.md, platform facts).
// What is drawn are the layers (ui/scene_layer.h, ui/layers/): the view hands them the scene's
// contents and asks them for bounds, pickable props and their level of detail. VTK headers stay
// in the .cc files: they are slow to compile.
//
// Why a native window and not a QOpenGLWidget: a QOpenGLWidget makes Qt compose the whole main
// window with OpenGL on every repaint of any widget; without a GPU (Mesa's software OpenGL) each
// composition of a 1920×1200 window took 12–35 ms, several times a frame, and the GUI thread
// stalled for 60–150 ms during a replay. In its own window the scene renders only when it
// changes and the widgets around it flush as plain images.
//
// Mouse: left drag orbits, middle drag (or Shift + left) pans, right drag or the wheel zooms.
//
//   auto* view = new VtkView(parent);
//   connect(view, &VtkView::FrameRendered, ...);  // after every repaint
//   view->ShowField(snapshot);                    // every layer that draws the field updates
//   view->SetLayerVisible("voxels", true);
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <QImage>
#include <QPoint>
#include <QWidget>

#include <Eigen/Core>

#include "engine/core/geometry.h"
#include "engine/field/site_selector.h"
#include "engine/session/vehicle_options.h"
#include "ui/scene_layer.h"

class QWindow;

namespace perch {
struct FieldSnapshot;
struct SceneSnapshot;
}

namespace perch::ui {

// The OpenGL format the view needs (VTK's OpenGL2 backend: a 3.2 core profile, depth, stencil,
// 4x multisampling), as the default for every window: call before the QApplication exists.
// perch-gui and the GUI tests both call it, so the tests draw what the analyst sees.
void SetSceneSurfaceFormat();

class VtkView : public QWidget {
  Q_OBJECT

 public:
  explicit VtkView(QWidget* parent = nullptr);
  ~VtkView() override;

  // An oblique view of the ground grid from the south-east, as a first look at a scene.
  void ResetView();
  // Looking straight down with north up: the analyst's map view.
  void TopView();
  // Frames every shown layer that has an extent (the grid is only a reference).
  void FitAll();
  // Whether the analyst moved the camera (drag or wheel) since the last FitAll.
  bool camera_moved() const;
  // Number of completed renders; 0 until the first frame is on screen.
  int frames_rendered() const;
  // Everything on screen at full detail, nothing pending (the view has settled: see
  // RequestRender). What a snapshot waits for.
  bool at_full_detail() const;

  // The scene's contents, handed to every layer.
  // The flown path of the camera (world frame, metres); frames the view on it.
  void ShowFlightPath(const std::vector<std::array<double, 3>>& camera_centres_m);
  // The points a scene update brought (it continues the cloud shown, or with its first point 0
  // starts a new one) and the OctoMap's voxels.
  void ShowScene(std::shared_ptr<const SceneSnapshot> scene);
  void ClearCloud();
  // The field's top surface with its scale bar and its ranked candidates. The site is the
  // window's to show (ShowSite): it follows the interest point the analyst places now, which the
  // snapshot's own site may not.
  void ShowField(std::shared_ptr<const FieldSnapshot> field);
  void ShowSite(const std::optional<LandingSite>& site);
  void ShowInterestPoint(const std::optional<Eigen::Vector3d>& point_m);
  // The landing plan and what is drawn with it (null: none).
  void ShowPlan(std::shared_ptr<const PlanPreview> plan);
  // Where the plan fails the export's checks (the export dialog's), marked on it; empty: none.
  void ShowViolations(const std::vector<Eigen::Vector3d>& points_m);
  // The current frame's camera as a frustum (`focal_px`, `width` x `height` of its image).
  void ShowCamera(const Pose& world_from_camera, double focal_px, int width, int height);
  // The run's vehicle (the site is drawn as its footprint), and the one shown.
  void ShowVehicle(const VehicleOptions& vehicle);
  const VehicleOptions& vehicle() const;
  // While a replay runs the cloud is drawn coarse (as while anything changes); when it has
  // ended it is filled in once the view is still.
  void SetReplayRunning(bool running);

  // The layers, in listing order, and what the analyst sets on them (by layer id).
  const std::vector<std::unique_ptr<SceneLayer>>& layers() const;
  void SetLayerVisible(const std::string& id, bool visible);
  bool layer_visible(const std::string& id) const;
  void SetLayerControl(const std::string& id, const std::string& key, double value);
  // Keep the camera's focal point on the vehicle as frames are shown.
  void SetFollowVehicle(bool follow);
  int cloud_points() const;     // drawn
  int field_cells() const;      // drawn
  int candidate_count() const;  // the field's candidates (the best 100 are drawn)

  // The world point under a view position (logical pixels), on the field, the cloud or the
  // voxels; what a click places the interest point with.
  bool PickAt(const QPoint& position, Eigen::Vector3d* world_m) const;
  // The world point's position in the view (logical pixels); false when it is behind the camera.
  bool ProjectToView(const Eigen::Vector3d& world_m, QPoint* position) const;
  // The scene as it is on screen (device pixels, with the device pixel ratio set): a native
  // window is not part of QWidget::grab, so window snapshots paint this over the view's place.
  QImage GrabScene();
  // The scene rendered off screen at `size_px` (framebuffer pixels), as the view frames it now,
  // lines, points and text scaled as on a screen of that size: a figure at any resolution, with
  // no window around it. Null, with `error` saying why, when the OpenGL implementation cannot
  // hold a framebuffer of that size.
  QImage RenderImage(const QSize& size_px, QString* error);
  // A repaint of the scene on the next turn of the event loop after a change (QWidget::update
  // repaints only the widget around the native window): the layers coarse until the view has
  // been still for a moment, then whole.
  void RequestRender();
  // Stops refining towards full detail until the next change (RequestRender): a change is on
  // its way (a re-plan), and a full-detail render under way when it arrives would hold it up.
  void PauseRefinement();
  // The native window the scene draws in: where the analyst's mouse events arrive.
  QWindow* surface_window() const;

 signals:
  void FrameRendered();
  // A click (press and release without a drag) on a point of the scene.
  void PointPicked(double x_m, double y_m, double z_m);

 protected:
  void mousePressEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;

 private:
  class Surface;  // the native OpenGL window (in the .cc); it calls the three below
  void InitializeGl();
  void ResizeGl(int width, int height);
  void PaintGl();
  void SetEventPosition(const QPointF& position, Qt::KeyboardModifiers modifiers);
  void ForwardMouse(QMouseEvent* event, bool press);
  void ScaleForPixelRatio(double ratio);
  bool ContentBounds(double bounds[6]) const;
  // Shows each layer that is wanted and has content; after every change of content.
  void ApplyVisibility();
  void RefineStep();
  void RemoveWarmUpProps();
  SceneLayer* Find(const std::string& id) const;
  int Count(const std::string& id) const;  // what the layer draws; 0 without it
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Surface* surface_ = nullptr;  // owned by its window container, a child of this widget
};

}  // namespace perch::ui
