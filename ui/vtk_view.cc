#include "ui/vtk_view.h"
#include "ui/vtk_view_impl.h"

#include <algorithm>
#include <limits>
#include <map>

#include <QMouseEvent>
#include <QOpenGLWindow>
#include <QSurfaceFormat>
#include <QTimer>
#include <QVBoxLayout>
#include <QWheelEvent>

#include <vtkCamera.h>
#include <vtkCellPicker.h>
#include <vtkCoordinate.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkGenericRenderWindowInteractor.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkNew.h>
#include <vtkOpenGLState.h>
#include <vtkProp.h>
#include <vtkPropCollection.h>
#include <vtkRenderer.h>

#include "engine/pipeline/pipeline_observer.h"

namespace perch::ui {
namespace {

// The layers' level of detail: coarse while anything changes; when the view has been still for
// kSettleMs, a refine step every kRefineIntervalMs until every layer is at full detail.
constexpr int kSettleMs = 300;
constexpr int kRefineIntervalMs = 40;
// While a replay runs, the view paints at most once in kReplayPaintFactor times its last
// paint's time (RequestRender), within [kMinReplayPaintMs, kMaxReplayPaintMs]: the 3D view then
// takes at most an eighth of the GUI thread from the run. With a GPU (a few ms a paint) that is 10
// a second; in software OpenGL (30-40 ms on this machine class) 2 to 3.
constexpr double kReplayPaintFactor = 8;
constexpr int kMinReplayPaintMs = 100, kMaxReplayPaintMs = 1000;
constexpr double kPickTolerance = 0.004;  // of the window's diagonal: about 6 px on a laptop screen

}  // namespace

void SetSceneSurfaceFormat() {
  QSurfaceFormat format;
  format.setRenderableType(QSurfaceFormat::OpenGL);
  format.setVersion(3, 2);
  format.setProfile(QSurfaceFormat::CoreProfile);
  format.setDepthBufferSize(24);
  format.setStencilBufferSize(8);
  format.setSamples(4);
  QSurfaceFormat::setDefaultFormat(format);
}

// The native window VTK draws in. Its mouse and wheel events go to the VtkView's handlers (the
// window fills the widget: their coordinates are the same), so a click reaches the same code
// whether it lands on the window or is sent to the widget.
class VtkView::Surface : public QOpenGLWindow {
 public:
  explicit Surface(VtkView* owner) : QOpenGLWindow(QOpenGLWindow::NoPartialUpdate), owner_(owner) {}

 protected:
  void initializeGL() override { owner_->InitializeGl(); }
  void resizeGL(int width, int height) override { owner_->ResizeGl(width, height); }
  void paintGL() override { owner_->PaintGl(); }
  void mousePressEvent(QMouseEvent* event) override { owner_->mousePressEvent(event); }
  void mouseReleaseEvent(QMouseEvent* event) override { owner_->mouseReleaseEvent(event); }
  void mouseMoveEvent(QMouseEvent* event) override { owner_->mouseMoveEvent(event); }
  void wheelEvent(QWheelEvent* event) override { owner_->wheelEvent(event); }

 private:
  VtkView* owner_;
};

VtkView::VtkView(QWidget* parent) : QWidget(parent), impl_(std::make_unique<Impl>()) {
  setObjectName("vtkView");
  setMinimumSize(320, 240);
  surface_ = new Surface(this);
  QWidget* container = QWidget::createWindowContainer(surface_, this);
  container->setObjectName("vtkViewSurface");
  container->setFocusPolicy(Qt::StrongFocus);
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->addWidget(container);

  Impl& d = *impl_;
  // Qt owns the OpenGL context and the window; VTK renders into whatever Qt has bound.
  d.window->SetOwnContext(false);
  d.window->SetFrameBlitModeToBlitToCurrent();
  d.window->SetMultiSamples(0);  // the window's own format does the multisampling
  d.window->AddRenderer(d.renderer);
  d.interactor->SetRenderWindow(d.window);
  d.interactor->SetInteractorStyle(d.style);
  // The interactor must never render on its own: outside paintGL the wrong framebuffer is
  // bound. Every forwarded event schedules a Qt repaint instead.
  d.interactor->EnableRenderOff();
  d.renderer->GradientBackgroundOn();
  d.renderer->SetBackground(0.11, 0.14, 0.18);   // bottom
  d.renderer->SetBackground2(0.20, 0.24, 0.30);  // top
  for (const auto& layer : d.layers) layer->Attach(d.renderer);
  for (const auto& layer : d.layers) layer->AddWarmUpProps(&d.warm_up);
  for (vtkProp* p : d.warm_up) d.renderer->AddViewProp(p);
  d.picker->SetTolerance(kPickTolerance);
  d.settle = new QTimer(this);
  d.settle->setSingleShot(true);
  d.settle->setInterval(kSettleMs);
  connect(d.settle, &QTimer::timeout, this, [this] {
    if (!impl_->replay_running) impl_->refine->start();
  });
  d.refine = new QTimer(this);
  d.refine->setInterval(kRefineIntervalMs);
  connect(d.refine, &QTimer::timeout, this, &VtkView::RefineStep);
  d.replay_paint = new QTimer(this);
  d.replay_paint->setSingleShot(true);
  connect(d.replay_paint, &QTimer::timeout, this, [this] { surface_->update(); });
  connect(surface_, &QOpenGLWindow::frameSwapped, this, [this] {
    impl_->last_paint_ms = impl_->paint_clock.nsecsElapsed() / 1e6;  // the render and the swap
  });
  ApplyVisibility();
  ResetView();
}

VtkView::~VtkView() {
  // The surface (a grandchild) outlives this body: VTK frees its OpenGL objects in its context.
  if (surface_->isValid()) {
    surface_->makeCurrent();
    impl_->window->Finalize();
    surface_->doneCurrent();
  }
}

QWindow* VtkView::surface_window() const { return surface_; }

QImage VtkView::GrabScene() {
  QImage image = surface_->grabFramebuffer();
  image.setDevicePixelRatio(surface_->devicePixelRatio());
  return image;
}

const std::vector<std::unique_ptr<SceneLayer>>& VtkView::layers() const { return impl_->layers; }

SceneLayer* VtkView::Find(const std::string& id) const {
  for (const auto& layer : impl_->layers) {
    if (layer->id() == id) return layer.get();
  }
  return nullptr;
}

void VtkView::ApplyVisibility() {
  for (const auto& layer : impl_->layers) layer->SetVisible(layer->wanted() && layer->has_content());
}

void VtkView::SetLayerVisible(const std::string& id, bool visible) {
  if (SceneLayer* layer = Find(id)) layer->set_wanted(visible);
  ApplyVisibility();
  RequestRender();
}

bool VtkView::layer_visible(const std::string& id) const {
  const SceneLayer* layer = Find(id);
  return layer && layer->wanted();
}

void VtkView::SetLayerControl(const std::string& id, const std::string& key, double value) {
  if (SceneLayer* layer = Find(id)) layer->SetControl(key, value);
  ApplyVisibility();
  RequestRender();
}

void VtkView::SetFollowVehicle(bool follow) { SetLayerControl("camera", "follow", follow ? 1 : 0); }

int VtkView::Count(const std::string& id) const {
  const SceneLayer* layer = Find(id);
  return layer ? layer->count() : 0;
}
int VtkView::cloud_points() const { return Count("cloud"); }
int VtkView::field_cells() const { return Count("field"); }
int VtkView::candidate_count() const { return Count("candidates"); }

void VtkView::ShowFlightPath(const std::vector<std::array<double, 3>>& centres) {
  for (const auto& layer : impl_->layers) layer->OnFlightPath(centres);
  ApplyVisibility();
  FitAll();
}

void VtkView::ShowScene(std::shared_ptr<const SceneSnapshot> scene) {
  if (!scene) return;
  for (const auto& layer : impl_->layers) layer->OnScene(scene);
  ApplyVisibility();
  RequestRender();
}

void VtkView::ClearCloud() {
  for (const auto& layer : impl_->layers) layer->OnClearScene();
  ApplyVisibility();
  RequestRender();
}

void VtkView::ShowPlan(std::shared_ptr<const PlanPreview> plan) {
  for (const auto& layer : impl_->layers) layer->OnPlan(plan);
  ApplyVisibility();
  RequestRender();
}

void VtkView::ShowViolations(const std::vector<Eigen::Vector3d>& points_m) {
  for (const auto& layer : impl_->layers) layer->OnViolations(points_m);
  ApplyVisibility();
  RequestRender();
}

void VtkView::ShowField(std::shared_ptr<const FieldSnapshot> field) {
  if (!field) return;
  for (const auto& layer : impl_->layers) layer->OnField(field);
  ApplyVisibility();
  RequestRender();
}

void VtkView::ShowSite(const std::optional<LandingSite>& site) {
  for (const auto& layer : impl_->layers) layer->OnSite(site);
  ApplyVisibility();
  RequestRender();
}

void VtkView::ShowInterestPoint(const std::optional<Eigen::Vector3d>& point_m) {
  for (const auto& layer : impl_->layers) layer->OnInterestPoint(point_m);
  ApplyVisibility();
  RequestRender();
}

void VtkView::ShowCamera(const Pose& world_from_camera, double focal_px, int width, int height) {
  for (const auto& layer : impl_->layers) layer->OnCamera(world_from_camera, focal_px, width, height);
  ApplyVisibility();
  RequestRender();
}

const VehicleOptions& VtkView::vehicle() const { return impl_->vehicle; }

void VtkView::ShowVehicle(const VehicleOptions& vehicle) {
  // The layers draw the vehicle's size only: the same size is nothing to draw again (every
  // weight change applies the options, and a render costs the re-plan tens of ms).
  if (impl_->frames_rendered > 0 && vehicle.radius_m == impl_->vehicle.radius_m) {
    impl_->vehicle = vehicle;
    return;
  }
  impl_->vehicle = vehicle;
  for (const auto& layer : impl_->layers) layer->OnVehicle(vehicle);
  RequestRender();
}

void VtkView::SetReplayRunning(bool running) {
  impl_->replay_running = running;
  RequestRender();  // coarse now; when it has ended, fine once the view is still
}

void VtkView::RequestRender() {
  Impl& d = *impl_;
  d.refine->stop();
  for (const auto& layer : d.layers) layer->ShowCoarse();
  d.settle->start();  // again: kSettleMs after the last change
  d.paint_pending = true;
  // A replay changes the scene with every frame, and a render in software OpenGL takes tens of
  // milliseconds on the cores the run needs: while it runs, one paint at the interval the last
  // paint's time sets takes in every change since the last (the image dock still follows the frames).
  if (d.replay_running) {
    if (!d.replay_paint->isActive()) {
      d.replay_paint->start(std::clamp(static_cast<int>(kReplayPaintFactor * d.last_paint_ms), kMinReplayPaintMs,
                                       kMaxReplayPaintMs));
    }
    return;
  }
  surface_->update();
}

void VtkView::PauseRefinement() {
  impl_->refine->stop();
  impl_->settle->stop();
}

void VtkView::RefineStep() {
  Impl& d = *impl_;
  bool more = false;
  for (const auto& layer : d.layers) more = layer->RefineStep() || more;
  if (!more) d.refine->stop();  // the last pass
  d.paint_pending = true;
  surface_->update();  // not RequestRender: that is for changes, and would go coarse again
}

void VtkView::RemoveWarmUpProps() {
  Impl& d = *impl_;
  if (d.warm_up.empty()) return;
  for (vtkProp* p : d.warm_up) d.renderer->RemoveViewProp(p);
  d.warm_up.clear();
  for (const auto& layer : d.layers) layer->EndWarmUp();
  ApplyVisibility();
  RequestRender();
}

int VtkView::frames_rendered() const { return impl_->frames_rendered; }

bool VtkView::at_full_detail() const {
  const Impl& d = *impl_;
  if (d.paint_pending || d.settle->isActive() || d.refine->isActive() || d.frames_rendered == 0) return false;
  return std::all_of(d.layers.begin(), d.layers.end(), [](const auto& layer) { return layer->at_full_detail(); });
}

bool VtkView::camera_moved() const { return impl_->camera_moved; }

void VtkView::ResetView() {
  vtkCamera* camera = impl_->renderer->GetActiveCamera();
  camera->SetFocalPoint(0, 0, 0);
  camera->SetPosition(14, -19, 12);
  camera->SetViewUp(0, 0, 1);
  camera->SetViewAngle(40);
  impl_->renderer->ResetCameraClippingRange();
  RequestRender();
}

void VtkView::TopView() {
  Impl& d = *impl_;
  vtkCamera* camera = d.renderer->GetActiveCamera();
  camera->SetFocalPoint(0, 0, 0);
  camera->SetPosition(0, 0, 60);
  camera->SetViewUp(0, 1, 0);
  double b[6];
  if (ContentBounds(b)) d.renderer->ResetCamera(b);  // straight down on the content, fitted
  d.renderer->ResetCameraClippingRange();
  RequestRender();
}

// The union of the bounds of the layers shown.
bool VtkView::ContentBounds(double bounds[6]) const {
  bounds[0] = bounds[2] = bounds[4] = std::numeric_limits<double>::max();
  bounds[1] = bounds[3] = bounds[5] = -std::numeric_limits<double>::max();
  for (const auto& layer : impl_->layers) {
    double b[6];
    if (!layer->wanted() || !layer->has_content() || !layer->Bounds(b)) continue;
    for (int k = 0; k < 3; ++k) {
      bounds[2 * k] = std::min(bounds[2 * k], b[2 * k]);
      bounds[2 * k + 1] = std::max(bounds[2 * k + 1], b[2 * k + 1]);
    }
  }
  return bounds[0] <= bounds[1];
}

void VtkView::FitAll() {
  Impl& d = *impl_;
  d.camera_moved = false;
  double b[6];
  if (!ContentBounds(b)) return ResetView();
  // The oblique look from the south-east, a little further out than VTK's tight fit.
  vtkCamera* camera = d.renderer->GetActiveCamera();
  camera->SetFocalPoint(0, 0, 0);
  camera->SetPosition(0.55, -0.7, 0.45);
  camera->SetViewUp(0, 0, 1);
  d.renderer->ResetCamera(b);
  camera->Dolly(1 / 1.2);
  for (const auto& layer : d.layers) layer->OnFit(b);
  d.renderer->ResetCameraClippingRange();
  RequestRender();
}

bool VtkView::PickAt(const QPoint& position, Eigen::Vector3d* world_m) const {
  Impl& d = *impl_;
  const qreal ratio = devicePixelRatioF();
  const int x = static_cast<int>(position.x() * ratio), y = static_cast<int>((height() - position.y()) * ratio);
  // The layers' pickable props by rank: an exact hit on a surface first, then points within the
  // picker's tolerance.
  std::map<int, std::vector<vtkProp*>> ranks;
  for (const auto& layer : d.layers) layer->AddPickProps(&ranks[layer->pick_rank()]);
  d.picker->PickFromListOn();
  for (const auto& [rank, props] : ranks) {
    if (props.empty()) continue;
    d.picker->InitializePickList();
    for (vtkProp* p : props) d.picker->AddPickList(p);
    if (!d.picker->Pick(x, y, 0, d.renderer)) continue;
    double p[3];
    d.picker->GetPickPosition(p);
    *world_m = Eigen::Vector3d(p[0], p[1], p[2]);
    return true;
  }
  return false;
}

bool VtkView::ProjectToView(const Eigen::Vector3d& world_m, QPoint* position) const {
  vtkNew<vtkCoordinate> coordinate;
  coordinate->SetCoordinateSystemToWorld();
  coordinate->SetValue(world_m.x(), world_m.y(), world_m.z());
  double* display = coordinate->GetComputedDoubleDisplayValue(impl_->renderer);
  const qreal ratio = devicePixelRatioF();
  *position = QPoint(static_cast<int>(display[0] / ratio), static_cast<int>(height() - display[1] / ratio));
  return rect().contains(*position);
}

// VTK sizes text, points and lines in framebuffer pixels: at 200 % they would draw half as
// large as the widgets around them.
void VtkView::ScaleForPixelRatio(double ratio) {
  if (ratio == impl_->pixel_ratio) return;
  impl_->pixel_ratio = ratio;
  for (const auto& layer : impl_->layers) layer->ScaleForPixelRatio(ratio);
  RequestRender();
}

void VtkView::InitializeGl() {
  vtkGenericOpenGLRenderWindow* w = impl_->window;
  w->SetReadyForRendering(false);
  w->SetIsCurrent(true);
  w->OpenGLInitContext();
  w->SetReadyForRendering(true);
}

void VtkView::ResizeGl(int width, int height) {
  // Qt passes device-independent pixels; the framebuffer has devicePixelRatio times as many.
  const qreal ratio = surface_->devicePixelRatio();
  ScaleForPixelRatio(ratio);
  const int w = static_cast<int>(width * ratio + 0.5);
  const int h = static_cast<int>(height * ratio + 0.5);
  impl_->window->SetSize(w, h);
  impl_->interactor->SetSize(w, h);
}

void VtkView::PaintGl() {
  impl_->paint_clock.start();
  vtkGenericOpenGLRenderWindow* w = impl_->window;
  w->SetIsCurrent(true);
  // Qt and VTK share the context: VTK's cached state must be re-read and Qt's restored.
  vtkOpenGLState* state = w->GetState();
  state->Reset();
  state->Push();
  impl_->renderer->ResetCameraClippingRange();
  w->Render();
  state->Pop();
  if (!impl_->warm_up.empty()) QTimer::singleShot(0, this, &VtkView::RemoveWarmUpProps);
  ++impl_->frames_rendered;
  impl_->paint_pending = false;
  emit FrameRendered();
}

void VtkView::SetEventPosition(const QPointF& position, Qt::KeyboardModifiers modifiers) {
  // VTK counts framebuffer pixels from the bottom-left corner; Qt logical pixels from the top.
  const qreal ratio = devicePixelRatioF();
  impl_->interactor->SetEventInformationFlipY(static_cast<int>(position.x() * ratio),
                                              static_cast<int>(position.y() * ratio),
                                              modifiers & Qt::ControlModifier, modifiers & Qt::ShiftModifier);
}

void VtkView::ForwardMouse(QMouseEvent* event, bool press) {
  SetEventPosition(event->position(), event->modifiers());
  unsigned long vtk_event = 0;
  switch (event->button()) {
    case Qt::LeftButton:
      vtk_event = press ? vtkCommand::LeftButtonPressEvent : vtkCommand::LeftButtonReleaseEvent;
      break;
    case Qt::MiddleButton:
      vtk_event = press ? vtkCommand::MiddleButtonPressEvent : vtkCommand::MiddleButtonReleaseEvent;
      break;
    case Qt::RightButton:
      vtk_event = press ? vtkCommand::RightButtonPressEvent : vtkCommand::RightButtonReleaseEvent;
      break;
    default:
      return;
  }
  impl_->interactor->InvokeEvent(vtk_event, nullptr);
  if (impl_->dragged) RequestRender();  // a press or a click moves nothing
}

void VtkView::mousePressEvent(QMouseEvent* event) {
  impl_->press_position = event->position().toPoint();
  impl_->dragged = false;
  ForwardMouse(event, true);
}

void VtkView::mouseReleaseEvent(QMouseEvent* event) {
  ForwardMouse(event, false);
  // A click without a drag picks (a drag orbits, pans or zooms).
  if (event->button() != Qt::LeftButton || impl_->dragged) return;
  Eigen::Vector3d world;
  if (PickAt(event->position().toPoint(), &world)) emit PointPicked(world.x(), world.y(), world.z());
}

void VtkView::mouseMoveEvent(QMouseEvent* event) {
  constexpr int kDragThresholdPx = 4;
  if ((event->position().toPoint() - impl_->press_position).manhattanLength() > kDragThresholdPx &&
      event->buttons() != Qt::NoButton) {
    impl_->dragged = true;
    impl_->camera_moved = true;
  }
  SetEventPosition(event->position(), event->modifiers());
  impl_->interactor->InvokeEvent(vtkCommand::MouseMoveEvent, nullptr);
  if (event->buttons() != Qt::NoButton) RequestRender();  // hovering moves nothing
}

void VtkView::wheelEvent(QWheelEvent* event) {
  impl_->camera_moved = true;
  SetEventPosition(event->position(), event->modifiers());
  vtkGenericRenderWindowInteractor* i = impl_->interactor;
  const int steps = event->angleDelta().y();
  if (steps > 0) i->InvokeEvent(vtkCommand::MouseWheelForwardEvent, nullptr);
  if (steps < 0) i->InvokeEvent(vtkCommand::MouseWheelBackwardEvent, nullptr);
  RequestRender();
}

}  // namespace perch::ui
