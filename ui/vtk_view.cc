#include "ui/vtk_view.h"

#include <cmath>

#include <QMouseEvent>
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

namespace perch::ui {
namespace {

// The ground grid: the world's z = 0 plane, ±kGridHalfExtentM in x (east) and y (north), a line
// every metre and a brighter one every kMajorEveryM metres, so distances read off at a glance.
constexpr int kGridHalfExtentM = 20;
constexpr int kMajorEveryM = 5;
constexpr unsigned char kMinorRgb[3] = {112, 128, 146};
constexpr unsigned char kMajorRgb[3] = {165, 184, 204};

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

}  // namespace

struct VtkView::Impl {
  vtkNew<vtkGenericOpenGLRenderWindow> window;
  vtkNew<vtkRenderer> renderer;
  vtkNew<vtkGenericRenderWindowInteractor> interactor;
  vtkNew<vtkInteractorStyleTrackballCamera> style;
  vtkNew<vtkActor> grid;
  vtkNew<vtkAxesActor> axes;
  vtkNew<vtkActor> path;
  int frames_rendered = 0;
};

VtkView::VtkView(QWidget* parent) : QOpenGLWidget(parent), impl_(std::make_unique<Impl>()) {
  setObjectName("vtkView");
  setFocusPolicy(Qt::StrongFocus);
  setMinimumSize(320, 240);

  Impl& d = *impl_;
  // Qt owns the OpenGL context and the framebuffer; VTK renders into whatever Qt has bound.
  d.window->SetOwnContext(false);
  d.window->SetFrameBlitModeToBlitToCurrent();
  d.window->SetMultiSamples(0);  // QOpenGLWidget's framebuffer does the multisampling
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
  d.path->GetProperty()->SetRenderPointsAsSpheres(true);
  d.path->GetProperty()->LightingOff();
  d.path->VisibilityOff();
  d.renderer->AddActor(d.path);

  ResetView();
}

VtkView::~VtkView() {
  makeCurrent();
  impl_->window->Finalize();
  doneCurrent();
}

void VtkView::ResetView() {
  vtkCamera* camera = impl_->renderer->GetActiveCamera();
  camera->SetFocalPoint(0, 0, 0);
  camera->SetPosition(14, -19, 12);
  camera->SetViewUp(0, 0, 1);
  camera->SetViewAngle(40);
  impl_->renderer->ResetCameraClippingRange();
  update();
}

void VtkView::TopView() {
  vtkCamera* camera = impl_->renderer->GetActiveCamera();
  camera->SetFocalPoint(0, 0, 0);
  camera->SetPosition(0, 0, 60);
  camera->SetViewUp(0, 1, 0);
  impl_->renderer->ResetCameraClippingRange();
  update();
}

int VtkView::frames_rendered() const { return impl_->frames_rendered; }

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
  impl_->path->SetVisibility(!centres.empty());
  FitAll();
}

void VtkView::FitAll() {
  Impl& d = *impl_;
  d.grid->VisibilityOff();  // the grid is a reference, not content: keep it out of the bounds
  d.axes->VisibilityOff();
  const bool content = d.path->GetVisibility();
  if (content) d.renderer->ResetCamera();
  d.grid->VisibilityOn();
  d.axes->VisibilityOn();
  if (!content) return ResetView();
  // Keep the oblique look from the south-east, a little further out than VTK's tight fit.
  vtkCamera* camera = d.renderer->GetActiveCamera();
  double focal[3], position[3];
  camera->GetFocalPoint(focal);
  camera->GetPosition(position);
  const double distance = std::sqrt(std::pow(position[0] - focal[0], 2) + std::pow(position[1] - focal[1], 2) +
                                    std::pow(position[2] - focal[2], 2));
  const double dir[3] = {0.55, -0.7, 0.45};
  const double norm = std::sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
  camera->SetPosition(focal[0] + 1.2 * distance * dir[0] / norm, focal[1] + 1.2 * distance * dir[1] / norm,
                      focal[2] + 1.2 * distance * dir[2] / norm);
  camera->SetViewUp(0, 0, 1);
  d.renderer->ResetCameraClippingRange();
  update();
}

void VtkView::initializeGL() {
  vtkGenericOpenGLRenderWindow* w = impl_->window;
  w->SetReadyForRendering(false);
  w->SetIsCurrent(true);
  w->OpenGLInitContext();
  w->SetReadyForRendering(true);
}

void VtkView::resizeGL(int width, int height) {
  // Qt passes device-independent pixels; the framebuffer has devicePixelRatio times as many.
  const qreal ratio = devicePixelRatioF();
  const int w = static_cast<int>(width * ratio + 0.5);
  const int h = static_cast<int>(height * ratio + 0.5);
  impl_->window->SetSize(w, h);
  impl_->interactor->SetSize(w, h);
}

void VtkView::paintGL() {
  vtkGenericOpenGLRenderWindow* w = impl_->window;
  w->SetIsCurrent(true);
  // Qt and VTK share the context: VTK's cached state must be re-read and Qt's restored.
  vtkOpenGLState* state = w->GetState();
  state->Reset();
  state->Push();
  impl_->renderer->ResetCameraClippingRange();
  w->Render();
  state->Pop();
  ++impl_->frames_rendered;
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
  update();
}

void VtkView::mousePressEvent(QMouseEvent* event) { ForwardMouse(event, true); }

void VtkView::mouseReleaseEvent(QMouseEvent* event) { ForwardMouse(event, false); }

void VtkView::mouseMoveEvent(QMouseEvent* event) {
  SetEventPosition(event->position(), event->modifiers());
  impl_->interactor->InvokeEvent(vtkCommand::MouseMoveEvent, nullptr);
  update();
}

void VtkView::wheelEvent(QWheelEvent* event) {
  SetEventPosition(event->position(), event->modifiers());
  vtkGenericRenderWindowInteractor* i = impl_->interactor;
  const int steps = event->angleDelta().y();
  if (steps > 0) i->InvokeEvent(vtkCommand::MouseWheelForwardEvent, nullptr);
  if (steps < 0) i->InvokeEvent(vtkCommand::MouseWheelBackwardEvent, nullptr);
  update();
}

}  // namespace perch::ui
