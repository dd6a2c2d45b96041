#include "ui/vtk_view.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <unordered_map>

#include <QMouseEvent>
#include <QOpenGLWindow>
#include <QSurfaceFormat>
#include <QVBoxLayout>
#include <QPointer>
#include <QTimer>
#include <QWheelEvent>

#include <vtkActor.h>
#include <vtkAxesActor.h>
#include <vtkCaptionActor2D.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkGenericRenderWindowInteractor.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkNew.h>
#include <vtkOpenGLState.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>
#include <vtkCellData.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkCellPicker.h>
#include <vtkCoordinate.h>
#include <vtkFloatArray.h>
#include <vtkTypeInt32Array.h>
#include <vtkLookupTable.h>
#include <vtkPointData.h>
#include <vtkScalarBarActor.h>
#include <vtkSphereSource.h>
#include <opencv2/imgproc.hpp>

#include "engine/pipeline/pipeline_observer.h"

namespace perch::ui {
namespace {

// The ground grid: the world's z = 0 plane, ±kGridHalfExtentM in x (east) and y (north), a line
// every metre and a brighter one every kMajorEveryM metres, so distances read off at a glance.
constexpr int kGridHalfExtentM = 20;
constexpr int kMajorEveryM = 5;
constexpr unsigned char kMinorRgb[3] = {112, 128, 146};
constexpr unsigned char kMajorRgb[3] = {165, 184, 204};
// The cloud's two levels of detail. While anything changes (a replay, a drag, the timeline
// stepping) it draws every kCoarseStride-th point: in software OpenGL (no GPU) half a million
// points take 60-80 ms a repaint, an eighth of them about 20. When the view has been still for
// kSettleMs it goes back to all points, a chunk every kRefineIntervalMs the first time (each
// chunk's points are uploaded once), all chunks in one repaint after that.
constexpr std::size_t kCoarseStride = 8;
constexpr int kSettleMs = 300;
constexpr int kRefineIntervalMs = 40;
// A scene update's points go into chunks of at most this many: a chunk's first upload in one
// repaint (300 k points took 110 ms).
constexpr std::size_t kChunkPoints = 50000;

vtkSmartPointer<vtkPolyData> MakeGroundGrid() {
  vtkNew<vtkPoints> points;
  vtkNew<vtkCellArray> lines;
  vtkNew<vtkUnsignedCharArray> colours;
  colours->SetNumberOfComponents(3);
  colours->SetName("colour");
  const double e = kGridHalfExtentM;
  for (int i = -kGridHalfExtentM; i <= kGridHalfExtentM; ++i) {
    const unsigned char* rgb = (i % kMajorEveryM == 0) ? kMajorRgb : kMinorRgb;
    const vtkIdType a = points->InsertNextPoint(i, -e, 0);  // a line of constant x (north-south)
    const vtkIdType b = points->InsertNextPoint(i, e, 0);
    const vtkIdType c = points->InsertNextPoint(-e, i, 0);  // a line of constant y (east-west)
    const vtkIdType d = points->InsertNextPoint(e, i, 0);
    const vtkIdType ab[2] = {a, b};
    const vtkIdType cd[2] = {c, d};
    lines->InsertNextCell(2, ab);
    lines->InsertNextCell(2, cd);
    colours->InsertNextTypedTuple(rgb);
    colours->InsertNextTypedTuple(rgb);
  }
  auto grid = vtkSmartPointer<vtkPolyData>::New();
  grid->SetPoints(points);
  grid->SetLines(lines);
  grid->GetCellData()->SetScalars(colours);
  return grid;
}

// Viridis (perceptually uniform, as the landing maps use it) as 256 RGB entries, from OpenCV.
const cv::Mat& Viridis() {
  static const cv::Mat rgb = [] {
    cv::Mat ramp(1, 256, CV_8UC1), bgr, out;
    for (int i = 0; i < 256; ++i) ramp.at<uint8_t>(0, i) = static_cast<uint8_t>(i);
    cv::applyColorMap(ramp, bgr, cv::COLORMAP_VIRIDIS);
    cv::cvtColor(bgr, out, cv::COLOR_BGR2RGB);
    return out;
  }();
  return rgb;
}

vtkSmartPointer<vtkLookupTable> ViridisTable(double low, double high) {
  auto table = vtkSmartPointer<vtkLookupTable>::New();
  table->SetNumberOfTableValues(256);
  table->SetRange(low, high);
  for (int i = 0; i < 256; ++i) {
    const cv::Vec3b c = Viridis().at<cv::Vec3b>(0, i);
    table->SetTableValue(i, c[0] / 255.0, c[1] / 255.0, c[2] / 255.0, 1.0);
  }
  table->Build();
  return table;
}

// Every `stride`-th point as a poly data of vertices. Filled through raw arrays: a million
// points in a few milliseconds, where a SetPoint and an InsertNextCell per point take ten times as long.
vtkSmartPointer<vtkPolyData> PointsPolyData(const std::vector<Eigen::Vector3f>& positions, std::size_t stride = 1) {
  const std::size_t n = (positions.size() + stride - 1) / stride;
  vtkNew<vtkFloatArray> xyz;
  xyz->SetNumberOfComponents(3);
  xyz->SetNumberOfTuples(static_cast<vtkIdType>(n));
  float* out = xyz->GetPointer(0);
  for (std::size_t i = 0; i < n; ++i) std::memcpy(out + 3 * i, positions[i * stride].data(), 3 * sizeof(float));
  vtkNew<vtkPoints> points;
  points->SetData(xyz);
  vtkNew<vtkTypeInt32Array> offsets, connectivity;  // vertex i is point i
  offsets->SetNumberOfValues(static_cast<vtkIdType>(n + 1));
  connectivity->SetNumberOfValues(static_cast<vtkIdType>(n));
  std::iota(offsets->GetPointer(0), offsets->GetPointer(0) + n + 1, 0);
  std::iota(connectivity->GetPointer(0), connectivity->GetPointer(0) + n, 0);
  vtkNew<vtkCellArray> vertices;
  vertices->SetData(offsets, connectivity);
  auto data = vtkSmartPointer<vtkPolyData>::New();
  data->SetPoints(points);
  data->SetVerts(vertices);
  return data;
}

// `actor` becomes a sphere of `radius_m` at `centre_m`.
void SetSphere(vtkActor* actor, const Eigen::Vector3d& centre_m, double radius_m) {
  vtkNew<vtkSphereSource> sphere;
  sphere->SetCenter(centre_m.x(), centre_m.y(), centre_m.z());
  sphere->SetRadius(radius_m);
  sphere->SetThetaResolution(24);
  sphere->SetPhiResolution(16);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(sphere->GetOutputPort());
  actor->SetMapper(mapper);
}

long long CellKey(int ix, int iy) { return (static_cast<long long>(ix) << 32) ^ static_cast<uint32_t>(iy); }

vtkSmartPointer<vtkUnsignedCharArray> Colours(std::size_t count) {
  auto colours = vtkSmartPointer<vtkUnsignedCharArray>::New();
  colours->SetNumberOfComponents(3);
  colours->SetName("colour");
  colours->SetNumberOfTuples(static_cast<vtkIdType>(count));
  return colours;
}

void SetMapperInput(vtkActor* actor, vtkPolyData* data) {
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(data);
  mapper->SetScalarModeToUsePointData();
  actor->SetMapper(mapper);
}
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

const char* SceneLayerName(SceneLayer layer) {
  switch (layer) {
    case SceneLayer::kCloud: return "Point cloud";
    case SceneLayer::kVoxels: return "OctoMap voxels";
    case SceneLayer::kField: return "Confidence field";
    case SceneLayer::kCandidates: return "Candidate sites (the 100 best)";
    case SceneLayer::kSite: return "Selected site";
    case SceneLayer::kInterest: return "Interest point";
    case SceneLayer::kCamera: return "Camera frustum";
    case SceneLayer::kPath: return "Flown path";
    case SceneLayer::kGrid: return "Ground grid";
  }
  return "";
}

struct VtkView::Impl {
  vtkNew<vtkGenericOpenGLRenderWindow> window;
  vtkNew<vtkRenderer> renderer;
  vtkNew<vtkGenericRenderWindowInteractor> interactor;
  vtkNew<vtkInteractorStyleTrackballCamera> style;
  vtkNew<vtkActor> grid;
  vtkNew<vtkAxesActor> axes;
  vtkNew<vtkActor> path;
  // The cloud as chunks, one per scene update with the points it added: an update uploads only
  // its own points (replacing one big data set stalled the GUI thread for 100s of ms in
  // software OpenGL). Each chunk has a coarse and a fine mapper (see kCoarseStride), so a
  // million points stay interactive.
  struct Chunk {
    vtkSmartPointer<vtkActor> actor;
    vtkSmartPointer<vtkPolyDataMapper> coarse, fine;  // fine: built when first shown
    std::shared_ptr<const SceneSnapshot> scene;       // its points (shared with the worker: no copy)
    std::size_t begin = 0, end = 0;                   // the scene's points it draws
    bool fine_shown = false;
  };
  bool replay_running = false;  // coarse until it ends, whatever the pauses
  QTimer* settle = nullptr;  // single shot, kSettleMs after the last change: then refine
  QTimer* refine = nullptr;  // one chunk per tick to its fine mapper
  bool paint_pending = false;  // an update() not yet painted
  std::vector<Chunk> chunks;
  std::size_t point_count = 0;  // in all chunks
  std::vector<Eigen::Vector3f> voxel_centres;
  double point_size = 2.0;   // logical pixels
  double pixel_ratio = 1.0;  // framebuffer pixels per logical pixel
  float height_low = 0, height_high = 1;  // the height colour scale, metres
  vtkNew<vtkActor> voxels, field, candidates, top_candidates, site, interest, camera;
  vtkNew<vtkScalarBarActor> field_bar;
  vtkNew<vtkCellPicker> picker;
  // Grey by default: the field's viridis then stands out against the cloud.
  CloudColouring colouring = CloudColouring::kIntensity;
  std::array<bool, kSceneLayerCount> visible{};
  bool follow = false;
  bool has_site = false, has_interest = false;
  bool has_camera = false;
  Eigen::Vector3d vehicle_m = Eigen::Vector3d::Zero();
  int field_cells = 0, candidates_shown = 0;
  QPoint press_position;
  bool dragged = false;
  bool camera_moved = false;  // by the analyst (a drag or the wheel) since the last fit
  std::shared_ptr<const FieldSnapshot> field_snapshot;  // the one shown
  double field_floor = 0.05;  // cells of a lower mean are not drawn
  int frames_rendered = 0;

  vtkProp* Layer(SceneLayer layer) {
    switch (layer) {
      case SceneLayer::kCloud: return nullptr;  // the chunks
      case SceneLayer::kVoxels: return voxels;
      case SceneLayer::kField: return field;
      case SceneLayer::kCandidates: return candidates;
      case SceneLayer::kSite: return site;
      case SceneLayer::kInterest: return interest;
      case SceneLayer::kCamera: return camera;
      case SceneLayer::kPath: return path;
      case SceneLayer::kGrid: return grid;
    }
    return nullptr;
  }
  // Stand-ins of every kind of layer, drawn in the first frame only: in software OpenGL the
  // shaders a layer needs take 100s of ms to compile, and they compile when the window first
  // shows instead of when a replay delivers the layer (a stall of the GUI thread).
  std::vector<vtkSmartPointer<vtkProp>> warm_up;
  // A new chunk's actor, drawn coarse.
  void MakeChunkActor(Chunk* chunk) {
    chunk->actor = vtkSmartPointer<vtkActor>::New();
    chunk->actor->GetProperty()->SetPointSize(static_cast<float>(point_size * pixel_ratio));
    chunk->actor->GetProperty()->LightingOff();
    MakeCoarseMapper(chunk);
    renderer->AddActor(chunk->actor);
  }
  // The chunk's coarse mapper anew (a new chunk, or new colours); the fine one is then rebuilt
  // when next shown.
  void MakeCoarseMapper(Chunk* chunk) {
    chunk->coarse = ChunkMapper(*chunk, kCoarseStride);
    chunk->fine = nullptr;
    chunk->fine_shown = false;
    chunk->actor->SetMapper(chunk->coarse);
  }
  // Every chunk coarse: cheap, their coarse points are on the renderer already.
  void ShowCoarse() {
    for (Chunk& c : chunks) {
      if (!c.fine_shown) continue;
      c.actor->SetMapper(c.coarse);
      c.fine_shown = false;
    }
  }
  // A mapper of every stride-th point of a chunk with its colour.
  vtkSmartPointer<vtkPolyDataMapper> ChunkMapper(const Chunk& chunk, std::size_t stride) const;
  // The colours of every stride-th point of a scene update, as the colouring says.
  vtkSmartPointer<vtkUnsignedCharArray> CloudColours(const Chunk& chunk, std::size_t stride) const;
  // A layer shows when the analyst wants it and it has content.
  void Apply(SceneLayer layer, bool has_content) {
    const bool on = visible[static_cast<int>(layer)] && has_content;
    if (layer == SceneLayer::kCloud) {
      for (Chunk& c : chunks) c.actor->SetVisibility(on);
      return;
    }
    Layer(layer)->SetVisibility(on);
    if (layer == SceneLayer::kCandidates) top_candidates->SetVisibility(on);
    if (layer == SceneLayer::kField) field_bar->SetVisibility(on);
  }
};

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

  vtkNew<vtkPolyDataMapper> grid_mapper;
  grid_mapper->SetInputData(MakeGroundGrid());
  d.grid->SetMapper(grid_mapper);
  d.grid->GetProperty()->SetLineWidth(1.0);
  d.grid->GetProperty()->LightingOff();
  d.grid->PickableOff();
  d.renderer->AddActor(d.grid);

  // Axes at the origin, 2 m long: x east (red), y north (green), z up (blue). Labels at a fixed
  // screen size, or they grow to fill the view when the camera comes close.
  d.axes->SetTotalLength(2.0, 2.0, 2.0);
  d.axes->SetShaftTypeToCylinder();
  d.axes->SetCylinderRadius(0.02);
  d.axes->SetXAxisLabelText("E");
  d.axes->SetYAxisLabelText("N");
  d.axes->SetZAxisLabelText("Up");
  for (vtkCaptionActor2D* caption : {d.axes->GetXAxisCaptionActor2D(), d.axes->GetYAxisCaptionActor2D(),
                                     d.axes->GetZAxisCaptionActor2D()}) {
    caption->GetTextActor()->SetTextScaleModeToNone();
    caption->GetCaptionTextProperty()->SetFontSize(14);
    caption->GetCaptionTextProperty()->BoldOff();
    caption->GetCaptionTextProperty()->ItalicOff();
    caption->GetCaptionTextProperty()->ShadowOff();
  }
  d.renderer->AddActor(d.axes);

  d.path->GetProperty()->SetColor(1.0, 0.75, 0.2);  // amber: the flown path
  d.path->GetProperty()->SetLineWidth(2.0);
  d.path->GetProperty()->SetPointSize(4.0);
  d.path->GetProperty()->LightingOff();
  d.path->VisibilityOff();
  d.renderer->AddActor(d.path);
  d.visible.fill(true);
  d.visible[static_cast<int>(SceneLayer::kVoxels)] = false;  // the cloud shows the same, finer
  d.voxels->GetProperty()->SetColor(0.75, 0.78, 0.85);
  d.voxels->GetProperty()->SetPointSize(5.0);
  d.voxels->GetProperty()->LightingOff();
  // Everything opaque: translucency costs extra full-window passes, and in software OpenGL each
  // repaint then takes longer than the GUI thread may stall.
  d.field->GetProperty()->LightingOff();
  d.candidates->GetProperty()->SetColor(1.0, 1.0, 1.0);  // white: the next ninety
  d.candidates->GetProperty()->SetPointSize(4.0);
  d.candidates->GetProperty()->LightingOff();
  d.candidates->PickableOff();
  d.top_candidates->GetProperty()->SetColor(1.0, 0.35, 0.85);  // magenta: the ten best
  d.top_candidates->GetProperty()->SetPointSize(9.0);
  d.top_candidates->PickableOff();
  d.site->GetProperty()->SetColor(0.0, 0.9, 1.0);  // cyan: the chosen site
  d.site->PickableOff();
  d.interest->GetProperty()->SetColor(1.0, 0.25, 0.2);  // red: the point to watch
  d.interest->PickableOff();
  d.camera->GetProperty()->SetColor(1.0, 0.75, 0.2);
  d.camera->GetProperty()->SetLineWidth(2.0);
  d.camera->GetProperty()->LightingOff();
  d.camera->PickableOff();
  d.path->PickableOff();
  d.field_bar->SetTitle("field");
  d.field_bar->GetTitleTextProperty()->SetFontSize(12);
  d.field_bar->GetLabelTextProperty()->SetFontSize(11);
  d.field_bar->UnconstrainedFontSizeOn();
  d.field_bar->SetNumberOfLabels(3);
  d.field_bar->SetLookupTable(ViridisTable(0, 1));
  d.field_bar->SetMaximumWidthInPixels(70);
  d.field_bar->SetMaximumHeightInPixels(260);
  d.field_bar->SetPosition(0.88, 0.05);
  for (vtkProp* prop : std::initializer_list<vtkProp*>{d.voxels, d.field, d.candidates, d.top_candidates,
                                                        d.site, d.interest, d.camera}) {
    prop->VisibilityOff();
    d.renderer->AddActor(prop);
  }
  d.field_bar->VisibilityOff();
  d.renderer->AddActor2D(d.field_bar);
  d.picker->SetTolerance(0.004);  // of the window's diagonal: about 6 px on a laptop screen
  AddWarmUpProps();
  d.settle = new QTimer(this);
  d.settle->setSingleShot(true);
  d.settle->setInterval(kSettleMs);
  connect(d.settle, &QTimer::timeout, this, [this] {
    if (!impl_->replay_running) impl_->refine->start();
  });
  d.refine = new QTimer(this);
  d.refine->setInterval(kRefineIntervalMs);
  connect(d.refine, &QTimer::timeout, this, &VtkView::RefineOneChunk);
  ResetView();
}

// One point with a colour (the cloud), one of the actor's colour (the candidates), one
// degenerate quad with colours (the field), a sphere (the site) and the scale bar: nothing
// shows (the quad has no area, the point sits under the axes' origin), but their shaders are
// built.
void VtkView::AddWarmUpProps() {
  Impl& d = *impl_;
  auto point = PointsPolyData({Eigen::Vector3f::Zero()});
  auto colour = Colours(1);
  colour->SetTypedTuple(0, kMinorRgb);
  point->GetPointData()->SetScalars(colour);
  auto cloud = vtkSmartPointer<vtkActor>::New();
  SetMapperInput(cloud, point);
  cloud->GetProperty()->LightingOff();
  vtkNew<vtkPoints> corners;
  for (int k = 0; k < 4; ++k) corners->InsertNextPoint(0, 0, 0);
  vtkNew<vtkCellArray> quad;
  const vtkIdType ids[4] = {0, 1, 2, 3};
  quad->InsertNextCell(4, ids);
  auto quad_colours = Colours(4);
  for (int k = 0; k < 4; ++k) quad_colours->SetTypedTuple(k, kMinorRgb);
  vtkNew<vtkPolyData> surface;
  surface->SetPoints(corners);
  surface->SetPolys(quad);
  surface->GetPointData()->SetScalars(quad_colours);
  vtkNew<vtkPolyDataMapper> surface_mapper;
  surface_mapper->SetInputData(surface);
  surface_mapper->SetColorModeToDirectScalars();
  auto field = vtkSmartPointer<vtkActor>::New();
  field->SetMapper(surface_mapper);
  field->GetProperty()->LightingOff();
  vtkNew<vtkSphereSource> sphere;
  sphere->SetRadius(1e-4);
  vtkNew<vtkPolyDataMapper> sphere_mapper;
  sphere_mapper->SetInputConnection(sphere->GetOutputPort());
  auto ball = vtkSmartPointer<vtkActor>::New();
  ball->SetMapper(sphere_mapper);
  // Points of one colour without scalars (the candidates): a shader of their own.
  auto marks = vtkSmartPointer<vtkActor>::New();
  SetMapperInput(marks, PointsPolyData({Eigen::Vector3f::Zero()}));
  marks->GetProperty()->LightingOff();
  for (vtkActor* a : {static_cast<vtkActor*>(cloud), field.Get(), ball.Get(), marks.Get()}) {
    a->PickableOff();
    d.renderer->AddActor(a);
  }
  d.warm_up = {cloud, field, ball, marks};
  d.field_bar->VisibilityOn();
}

void VtkView::RemoveWarmUpProps() {
  Impl& d = *impl_;
  if (d.warm_up.empty()) return;
  for (vtkProp* p : d.warm_up) d.renderer->RemoveViewProp(p);
  d.warm_up.clear();
  d.field_bar->SetVisibility(d.field_cells > 0 && d.visible[static_cast<int>(SceneLayer::kField)]);
  RequestRender();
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

int VtkView::frames_rendered() const { return impl_->frames_rendered; }

bool VtkView::at_full_detail() const {
  const Impl& d = *impl_;
  if (d.paint_pending || d.settle->isActive() || d.refine->isActive() || d.frames_rendered == 0) return false;
  return std::all_of(d.chunks.begin(), d.chunks.end(), [](const Impl::Chunk& c) { return c.fine_shown; });
}

bool VtkView::camera_moved() const { return impl_->camera_moved; }

void VtkView::ShowFlightPath(const std::vector<std::array<double, 3>>& centres) {
  vtkNew<vtkPoints> points;
  vtkNew<vtkCellArray> line;
  vtkNew<vtkCellArray> dots;
  std::vector<vtkIdType> ids;
  for (const auto& c : centres) {
    const vtkIdType id = points->InsertNextPoint(c[0], c[1], c[2]);
    ids.push_back(id);
    dots->InsertNextCell(1, &id);
  }
  if (ids.size() >= 2) line->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
  vtkNew<vtkPolyData> data;
  data->SetPoints(points);
  data->SetLines(line);
  data->SetVerts(dots);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(data);
  impl_->path->SetMapper(mapper);
  impl_->Apply(SceneLayer::kPath, !centres.empty());
  FitAll();
}

// What FitAll frames: the flown path, the field, and the cloud between its 1st and 99th
// percentile on each axis (a few stray far points would otherwise shrink the scene to a dot).
bool VtkView::ContentBounds(double bounds[6]) const {
  const Impl& d = *impl_;
  bounds[0] = bounds[2] = bounds[4] = std::numeric_limits<double>::max();
  bounds[1] = bounds[3] = bounds[5] = -std::numeric_limits<double>::max();
  auto merge = [&](const double* b) {
    for (int k = 0; k < 3; ++k) {
      bounds[2 * k] = std::min(bounds[2 * k], b[2 * k]);
      bounds[2 * k + 1] = std::max(bounds[2 * k + 1], b[2 * k + 1]);
    }
  };
  for (vtkActor* a : {d.path.Get(), d.field.Get()}) {
    if (a->GetVisibility() && a->GetMapper()) merge(a->GetBounds());
  }
  const bool cloud = !d.chunks.empty() && d.chunks.front().actor->GetVisibility();
  if (cloud) {
    std::vector<float> axis[3];
    for (const Impl::Chunk& c : d.chunks) {
      for (std::size_t i = c.begin; i < c.end; i += 16) {
        for (int k = 0; k < 3; ++k) axis[k].push_back(c.scene->points[i][k]);
      }
    }
    double b[6];
    for (int k = 0; k < 3 && !axis[0].empty(); ++k) {
      std::vector<float>& v = axis[k];
      const std::size_t lo = v.size() / 100, hi = v.size() - 1 - v.size() / 100;
      std::nth_element(v.begin(), v.begin() + lo, v.end());
      b[2 * k] = v[lo];
      std::nth_element(v.begin(), v.begin() + hi, v.end());
      b[2 * k + 1] = v[hi];
    }
    if (!axis[0].empty()) merge(b);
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
  // Axes a tenth of the content's size (2 m over a building, 30 cm over the box).
  const double size = std::max({b[1] - b[0], b[3] - b[2], b[5] - b[4]});
  const double length = std::clamp(size / 10, 0.2, 5.0);
  d.axes->SetTotalLength(length, length, length);
  d.axes->SetCylinderRadius(0.01);
  d.renderer->ResetCameraClippingRange();
  RequestRender();
}

// VTK sizes text, points and lines in framebuffer pixels: at 200 % they would draw half as
// large as the widgets around them.
void VtkView::ScaleForPixelRatio(double ratio) {
  Impl& d = *impl_;
  if (ratio == d.pixel_ratio) return;
  d.pixel_ratio = ratio;
  d.field_bar->GetTitleTextProperty()->SetFontSize(static_cast<int>(12 * ratio));
  d.field_bar->GetLabelTextProperty()->SetFontSize(static_cast<int>(11 * ratio));
  d.field_bar->SetMaximumWidthInPixels(static_cast<int>(70 * ratio));
  d.field_bar->SetMaximumHeightInPixels(static_cast<int>(260 * ratio));
  for (vtkCaptionActor2D* caption : {d.axes->GetXAxisCaptionActor2D(), d.axes->GetYAxisCaptionActor2D(),
                                     d.axes->GetZAxisCaptionActor2D()}) {
    caption->GetCaptionTextProperty()->SetFontSize(static_cast<int>(14 * ratio));
  }
  d.path->GetProperty()->SetLineWidth(static_cast<float>(2 * ratio));
  d.path->GetProperty()->SetPointSize(static_cast<float>(4 * ratio));
  d.camera->GetProperty()->SetLineWidth(static_cast<float>(2 * ratio));
  d.candidates->GetProperty()->SetPointSize(static_cast<float>(4 * ratio));
  d.top_candidates->GetProperty()->SetPointSize(static_cast<float>(9 * ratio));
  d.voxels->GetProperty()->SetPointSize(static_cast<float>(5 * ratio));
  SetPointSize(d.point_size);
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
                                              modifiers & Qt::ControlModifier,
                                              modifiers & Qt::ShiftModifier);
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

void VtkView::ShowScene(std::shared_ptr<const SceneSnapshot> scene) {
  Impl& d = *impl_;
  if (!scene) return;
  if (scene->first_point == 0 && d.point_count > 0) ClearCloud();  // a new run starts over
  if (scene->first_point != d.point_count) return;  // not the continuation of what is shown
  const bool first = d.chunks.empty();
  for (std::size_t begin = 0; begin < scene->points.size(); begin += kChunkPoints) {
    Impl::Chunk chunk;
    chunk.scene = scene;
    chunk.begin = begin;
    chunk.end = std::min(begin + kChunkPoints, scene->points.size());
    d.chunks.push_back(chunk);
  }
  d.point_count += scene->points.size();
  if (first) UpdateHeightScale();  // later updates keep the first one's scale
  for (std::size_t i = d.chunks.size(); i-- > 0 && d.chunks[i].scene == scene;) d.MakeChunkActor(&d.chunks[i]);
  d.voxel_centres = scene->voxels;
  if (d.visible[static_cast<int>(SceneLayer::kVoxels)]) ShowVoxels();
  d.Apply(SceneLayer::kCloud, d.point_count > 0);
  d.Apply(SceneLayer::kVoxels, !d.voxel_centres.empty());
  RequestRender();
}

void VtkView::ClearCloud() {
  Impl& d = *impl_;
  for (Impl::Chunk& c : d.chunks) d.renderer->RemoveActor(c.actor);
  d.chunks.clear();
  d.point_count = 0;
  d.voxel_centres.clear();
  d.Apply(SceneLayer::kVoxels, false);
  RequestRender();
}

void VtkView::ShowVoxels() {
  Impl& d = *impl_;
  SetMapperInput(d.voxels, PointsPolyData(d.voxel_centres));
  d.voxels->GetMapper()->ScalarVisibilityOff();
}

// The 1st and 99th percentile of the cloud's heights (a stray point does not flatten the
// scale), estimated on every 16th point.
void VtkView::UpdateHeightScale() {
  Impl& d = *impl_;
  std::vector<float> sample;
  for (const Impl::Chunk& c : d.chunks) {
    for (std::size_t i = c.begin; i < c.end; i += 16) sample.push_back(c.scene->points[i].z());
  }
  if (sample.empty()) return;
  const std::size_t a = sample.size() / 100, b = sample.size() - 1 - sample.size() / 100;
  std::nth_element(sample.begin(), sample.begin() + a, sample.end());
  d.height_low = sample[a];
  std::nth_element(sample.begin(), sample.begin() + b, sample.end());
  d.height_high = std::max(sample[b], d.height_low + 0.01f);
}

vtkSmartPointer<vtkPolyDataMapper> VtkView::Impl::ChunkMapper(const Chunk& chunk, std::size_t stride) const {
  const std::vector<Eigen::Vector3f>& all = chunk.scene->points;
  std::vector<Eigen::Vector3f> drawn;
  drawn.reserve((chunk.end - chunk.begin) / stride + 1);
  for (std::size_t i = chunk.begin; i < chunk.end; i += stride) drawn.push_back(all[i]);
  vtkSmartPointer<vtkPolyData> data = PointsPolyData(drawn);
  data->GetPointData()->SetScalars(CloudColours(chunk, stride));
  auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
  mapper->SetInputData(data);
  mapper->SetScalarModeToUsePointData();
  return mapper;
}

vtkSmartPointer<vtkUnsignedCharArray> VtkView::Impl::CloudColours(const Chunk& chunk, std::size_t stride) const {
  const Impl& d = *this;
  const SceneSnapshot& scene = *chunk.scene;
  auto colours = Colours((chunk.end - chunk.begin + stride - 1) / stride);
  unsigned char* rgb = colours->GetPointer(0);
  const float scale = 255 / (d.height_high - d.height_low);
  for (std::size_t i = chunk.begin; i < chunk.end; i += stride, rgb += 3) {
    if (d.colouring == CloudColouring::kIntensity) {
      rgb[0] = rgb[1] = rgb[2] = i < scene.intensity.size() ? scene.intensity[i] : 128;
      continue;
    }
    const int k = std::clamp(static_cast<int>((scene.points[i].z() - d.height_low) * scale), 0, 255);
    const cv::Vec3b c = Viridis().at<cv::Vec3b>(0, k);
    rgb[0] = c[0];
    rgb[1] = c[1];
    rgb[2] = c[2];
  }
  return colours;
}

// Every chunk again (the analyst changed the colouring): the height scale of the whole cloud.
void VtkView::RecolourCloud() {
  Impl& d = *impl_;
  UpdateHeightScale();
  for (Impl::Chunk& c : d.chunks) d.MakeCoarseMapper(&c);
  RequestRender();
}

void VtkView::SetReplayRunning(bool running) {
  impl_->replay_running = running;
  RequestRender();  // coarse now; when it has ended, fine once the view is still
}

void VtkView::RequestRender() {
  Impl& d = *impl_;
  d.refine->stop();
  d.ShowCoarse();
  d.settle->start();  // again: kSettleMs after the last change
  d.paint_pending = true;
  surface_->update();
}

// Chunks whose fine points were uploaded before all go fine in this repaint; of the others one
// is uploaded per tick.
void VtkView::RefineOneChunk() {
  Impl& d = *impl_;
  bool uploaded_one = false;
  for (Impl::Chunk& c : d.chunks) {
    if (c.fine_shown) continue;
    if (!c.fine) {
      if (uploaded_one) continue;
      c.fine = d.ChunkMapper(c, 1);
      uploaded_one = true;
    }
    c.actor->SetMapper(c.fine);
    c.fine_shown = true;
  }
  if (!uploaded_one) d.refine->stop();  // the last pass
  d.paint_pending = true;
  surface_->update();  // not RequestRender: that is for changes, and would go coarse again
}

void VtkView::ShowField(std::shared_ptr<const FieldSnapshot> field) {
  Impl& d = *impl_;
  if (!field) return;
  d.field_snapshot = field;
  // The top surface: one quad per cell at its height, coloured by the field's mean, a few cm up
  // (over the cloud's noise). The quads tile (smaller ones vanish when a cell is under a pixel
  // across); cells under the display floor are left out, so the cloud shows there (the ground,
  // where the field is 0) — an opaque cover would hide it, and translucency costs too much in
  // software OpenGL.
  constexpr double kSurfaceLiftM = 0.05;
  const double h = field->cell_m / 2;
  // Colours are mapped here (viridis, as the scale bar shows it) and drawn as they are: the
  // mapper then needs no lookup pass, and keeps one shader from snapshot to snapshot.
  vtkNew<vtkPoints> points;
  vtkNew<vtkCellArray> quads;
  const auto shown = std::count_if(field->top.begin(), field->top.end(),
                                   [&](const TopCell& c) { return c.mean >= d.field_floor; });
  auto colours = Colours(4 * static_cast<std::size_t>(shown));
  unsigned char* rgb = colours->GetPointer(0);
  const bool has_surface = field->surface_z_m.size() == field->top.size();
  for (std::size_t i = 0; i < field->top.size(); ++i) {
    const TopCell& c = field->top[i];
    if (c.mean < d.field_floor) continue;
    Eigen::Vector3d p = c.position_m;
    if (has_surface) p.z() = field->surface_z_m[i];  // on the surface, not at the node
    vtkIdType ids[4];
    const double corners[4][2] = {{-h, -h}, {h, -h}, {h, h}, {-h, h}};
    const cv::Vec3b colour = Viridis().at<cv::Vec3b>(0, std::clamp(static_cast<int>(c.mean * 255 + 0.5), 0, 255));
    for (int k = 0; k < 4; ++k, rgb += 3) {
      ids[k] = points->InsertNextPoint(p.x() + corners[k][0], p.y() + corners[k][1], p.z() + kSurfaceLiftM);
      std::memcpy(rgb, &colour[0], 3);
    }
    quads->InsertNextCell(4, ids);
  }
  vtkNew<vtkPolyData> surface;
  surface->SetPoints(points);
  surface->SetPolys(quads);
  surface->GetPointData()->SetScalars(colours);
  if (!d.field->GetMapper()) {
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetScalarModeToUsePointData();
    mapper->SetColorModeToDirectScalars();
    d.field->SetMapper(mapper);
  }
  vtkPolyDataMapper::SafeDownCast(d.field->GetMapper())->SetInputData(surface);
  d.field_cells = static_cast<int>(shown);
  // The best kRankedShown candidates just above the surface, the best kTopRanked larger (all
  // of them, thousands on a roof, would cover the field they come from).
  constexpr float kLiftM = 0.03f;
  constexpr std::size_t kTopRanked = 10, kRankedShown = 100;
  std::unordered_map<long long, float> surface_z;  // cell -> the surface height under it
  for (std::size_t i = 0; has_surface && i < field->top.size(); ++i) {
    surface_z[CellKey(field->top[i].ix, field->top[i].iy)] = field->surface_z_m[i];
  }
  std::vector<Eigen::Vector3f> all, top;
  for (std::size_t i = 0; i < std::min(field->candidates.size(), kRankedShown); ++i) {
    const LandingCandidate& c = field->candidates[i];
    Eigen::Vector3f p = c.position_m.cast<float>();
    if (auto it = surface_z.find(CellKey(c.ix, c.iy)); it != surface_z.end()) p.z() = it->second;
    p.z() += kLiftM + static_cast<float>(kSurfaceLiftM);
    (i < kTopRanked ? top : all).push_back(p);
  }
  SetMapperInput(d.candidates, PointsPolyData(all));
  SetMapperInput(d.top_candidates, PointsPolyData(top));
  d.candidates_shown = static_cast<int>(field->candidates.size());
  d.Apply(SceneLayer::kField, d.field_cells > 0);
  d.Apply(SceneLayer::kCandidates, d.candidates_shown > 0);
  ShowSite(field->site);
}

void VtkView::ShowSite(const std::optional<LandingSite>& site) {
  Impl& d = *impl_;
  // A sphere about a small vehicle's radius (0.15 m), just over the cell.
  if (site) SetSphere(d.site, site->cell.position_m + Eigen::Vector3d(0, 0, 0.1), 0.15);
  d.has_site = site.has_value();
  d.Apply(SceneLayer::kSite, d.has_site);
  RequestRender();
}

void VtkView::ShowInterestPoint(const std::optional<Eigen::Vector3d>& point_m) {
  Impl& d = *impl_;
  if (point_m) SetSphere(d.interest, *point_m, 0.12);
  d.has_interest = point_m.has_value();
  d.Apply(SceneLayer::kInterest, d.has_interest);
  RequestRender();
}

void VtkView::ShowCamera(const Pose& world_from_camera, double focal_px, int width, int height) {
  Impl& d = *impl_;
  if (focal_px <= 0 || width <= 0 || height <= 0) return;
  // The frustum to a depth of a third of the altitude above z = 0 (at least 0.5 m).
  const Eigen::Vector3d c = world_from_camera.translation;
  const double depth = std::max(0.5, c.z() / 3);
  vtkNew<vtkPoints> points;
  vtkNew<vtkCellArray> lines;
  const vtkIdType apex = points->InsertNextPoint(c.x(), c.y(), c.z());
  const double corners[4][2] = {{0, 0}, {double(width), 0}, {double(width), double(height)}, {0, double(height)}};
  vtkIdType ids[4];
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d ray((corners[k][0] - width / 2.0) / focal_px, (corners[k][1] - height / 2.0) / focal_px, 1);
    const Eigen::Vector3d p = world_from_camera * (ray * depth);
    ids[k] = points->InsertNextPoint(p.x(), p.y(), p.z());
    const vtkIdType edge[2] = {apex, ids[k]};
    lines->InsertNextCell(2, edge);
  }
  const vtkIdType rim[5] = {ids[0], ids[1], ids[2], ids[3], ids[0]};
  lines->InsertNextCell(5, rim);
  vtkNew<vtkPolyData> data;
  data->SetPoints(points);
  data->SetLines(lines);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(data);
  d.camera->SetMapper(mapper);
  d.Apply(SceneLayer::kCamera, true);
  // Following: move the camera with the vehicle, keeping the view's direction and distance.
  if (d.follow && d.has_camera) {
    vtkCamera* view = d.renderer->GetActiveCamera();
    double focal[3], position[3];
    view->GetFocalPoint(focal);
    view->GetPosition(position);
    const Eigen::Vector3d shift = c - d.vehicle_m;
    view->SetFocalPoint(focal[0] + shift.x(), focal[1] + shift.y(), focal[2] + shift.z());
    view->SetPosition(position[0] + shift.x(), position[1] + shift.y(), position[2] + shift.z());
  }
  d.vehicle_m = c;
  d.has_camera = true;
  RequestRender();
}

void VtkView::SetCloudColouring(CloudColouring colouring) {
  impl_->colouring = colouring;
  RecolourCloud();
}

void VtkView::SetPointSize(double pixels) {
  impl_->point_size = pixels;
  for (Impl::Chunk& c : impl_->chunks) {
    c.actor->GetProperty()->SetPointSize(static_cast<float>(pixels * impl_->pixel_ratio));
  }
  RequestRender();
}

void VtkView::SetLayerVisible(SceneLayer layer, bool visible) {
  Impl& d = *impl_;
  d.visible[static_cast<int>(layer)] = visible;
  bool content = true;
  switch (layer) {
    case SceneLayer::kCloud: content = d.point_count > 0; break;
    case SceneLayer::kVoxels:
      content = !d.voxel_centres.empty();
      if (visible && content) ShowVoxels();
      break;
    case SceneLayer::kField: content = d.field_cells > 0; break;
    case SceneLayer::kCandidates: content = d.candidates_shown > 0; break;
    case SceneLayer::kCamera: content = d.has_camera; break;
    case SceneLayer::kSite: content = d.has_site; break;
    case SceneLayer::kInterest: content = d.has_interest; break;
    case SceneLayer::kPath: content = d.path->GetMapper() != nullptr; break;
    case SceneLayer::kGrid: break;
  }
  d.Apply(layer, content);
  RequestRender();
}

bool VtkView::layer_visible(SceneLayer layer) const { return impl_->visible[static_cast<int>(layer)]; }

void VtkView::SetFollowVehicle(bool follow) { impl_->follow = follow; }

void VtkView::SetFieldFloor(double floor) {
  impl_->field_floor = floor;
  if (impl_->field_snapshot) ShowField(impl_->field_snapshot);
}

bool VtkView::PickAt(const QPoint& position, Eigen::Vector3d* world_m) const {
  Impl& d = *impl_;
  const qreal ratio = devicePixelRatioF();
  const int x = static_cast<int>(position.x() * ratio), y = static_cast<int>((height() - position.y()) * ratio);
  d.picker->InitializePickList();
  d.picker->PickFromListOn();
  // The field's surface first (a polygon: an exact hit), then the cloud and the voxels (points:
  // within the picker's tolerance).
  bool hit = false;
  if (d.field->GetVisibility()) {
    d.picker->AddPickList(d.field);
    hit = d.picker->Pick(x, y, 0, d.renderer);
  }
  if (!hit) {
    d.picker->InitializePickList();
    for (Impl::Chunk& c : d.chunks) {
      if (c.actor->GetVisibility()) d.picker->AddPickList(c.actor);
    }
    if (d.voxels->GetVisibility()) d.picker->AddPickList(d.voxels);
    hit = d.picker->GetPickList()->GetNumberOfItems() > 0 && d.picker->Pick(x, y, 0, d.renderer);
  }
  if (!hit) return false;
  double p[3];
  d.picker->GetPickPosition(p);
  *world_m = Eigen::Vector3d(p[0], p[1], p[2]);
  return true;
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

int VtkView::cloud_points() const { return static_cast<int>(impl_->point_count); }
int VtkView::field_cells() const { return impl_->field_cells; }
int VtkView::candidate_count() const { return impl_->candidates_shown; }

}  // namespace perch::ui
