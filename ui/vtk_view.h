// The 3D scene view: VTK rendering through vtkGenericOpenGLRenderWindow into a native OpenGL
// window (a QOpenGLWindow) that the widget holds in a window container. Debian's VTK Qt modules
// are Qt 5 builds, so the Qt 6 bridge is written here (design.md, platform facts). VTK headers
// stay in the .cc: they are slow to compile.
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
//   view->ResetView();
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <vector>

#include <QImage>
#include <QWidget>

class QWindow;
#include <QPoint>

#include <Eigen/Core>

#include "engine/core/geometry.h"
#include "engine/field/site_selector.h"

namespace perch {
struct FieldSnapshot;
struct SceneSnapshot;
}

namespace perch::ui {

// The 3D view's layers, each shown or hidden on its own (the layer list).
enum class SceneLayer { kCloud, kVoxels, kField, kCandidates, kSite, kInterest, kCamera, kPath, kGrid };
constexpr int kSceneLayerCount = 9;
const char* SceneLayerName(SceneLayer layer);  // "Point cloud", …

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
  // Whether the analyst moved the camera (drag or wheel) since the last FitAll.
  bool camera_moved() const;
  // Number of completed renders; 0 until the first frame is on screen.
  int frames_rendered() const;
  // Everything on screen at full detail, nothing pending (the view has settled: see
  // RequestRender). What a snapshot waits for.
  bool at_full_detail() const;
  // The flown path of the camera (world frame, metres) as a line with a dot per frame; empty
  // clears it. Frames the view on it.
  void ShowFlightPath(const std::vector<std::array<double, 3>>& camera_centres_m);
  // Frames every visible layer (the grid stays out of the bounds: it is only a reference).
  void FitAll();

  // Adds the points a scene update brought (it continues the cloud shown, or with its first
  // point 0 starts a new one) and shows the OctoMap's voxels.
  void ShowScene(std::shared_ptr<const SceneSnapshot> scene);
  void ClearCloud();
  // While a replay runs the cloud is drawn coarse (as while anything changes); when it has
  // ended it is filled in once the view is still (see kCoarseStride).
  void SetReplayRunning(bool running);
  // The field's top surface in viridis with a scale bar, and its ranked candidates (the best
  // ten larger).
  void ShowField(std::shared_ptr<const FieldSnapshot> field);
  void ShowSite(const std::optional<LandingSite>& site);
  void ShowInterestPoint(const std::optional<Eigen::Vector3d>& point_m);
  // The current frame's camera as a frustum (`focal_px`, `width` x `height` of its image).
  void ShowCamera(const Pose& world_from_camera, double focal_px, int width, int height);
  enum class CloudColouring { kHeight, kIntensity };
  void SetCloudColouring(CloudColouring colouring);
  void SetPointSize(double pixels);
  void SetLayerVisible(SceneLayer layer, bool visible);
  bool layer_visible(SceneLayer layer) const;
  // Keep the camera's focal point on the vehicle as frames are shown.
  void SetFollowVehicle(bool follow);
  // Field cells whose mean is under `floor` are not drawn (the cloud shows there); 0: all.
  void SetFieldFloor(double floor);
  // The world point under a view position (logical pixels), on the cloud, the field or the
  // voxels; what a click places the interest point with.
  bool PickAt(const QPoint& position, Eigen::Vector3d* world_m) const;
  // The world point's position in the view (logical pixels); false when it is behind the camera.
  bool ProjectToView(const Eigen::Vector3d& world_m, QPoint* position) const;
  int cloud_points() const;
  int field_cells() const;  // drawn
  int candidate_count() const;  // the field's candidates (the best 100 are drawn)
  // The scene as it is on screen (device pixels, with the device pixel ratio set): a native
  // window is not part of QWidget::grab, so window snapshots paint this over the view's place.
  QImage GrabScene();
  // A repaint of the scene on the next turn of the event loop after a change (QWidget::update
  // repaints only the widget around the native window): the cloud coarse until the view has
  // been still for a moment, then whole.
  void RequestRender();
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
  void RecolourCloud();
  void ScaleForPixelRatio(double ratio);
  bool ContentBounds(double bounds[6]) const;
  void AddWarmUpProps();
  void RefineOneChunk();
  void RemoveWarmUpProps();
  void UpdateHeightScale();
  void ShowVoxels();
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Surface* surface_ = nullptr;  // owned by its window container, a child of this widget
};

}  // namespace perch::ui
