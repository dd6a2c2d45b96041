// VtkView::RenderImage: the scene into an off-screen framebuffer of any size. VTK renders into
// whatever framebuffer is bound (the window blits to the current one, as for the screen), so the
// view's window is resized to the image for one render and then put back.
#include <QOpenGLContext>
#include <QOpenGLFramebufferObject>
#include <QOpenGLFunctions>
#include <QOpenGLWindow>

#include <vtkOpenGLState.h>

#include "ui/vtk_view.h"
#include "ui/vtk_view_impl.h"

namespace perch::ui {

QImage VtkView::RenderImage(const QSize& size_px, QString* error) {
  if (size_px.isEmpty()) {
    if (error) *error = tr("an image needs a width and a height of at least one pixel");
    return {};
  }
  if (!surface_window() || !surface_window()->isExposed() || frames_rendered() == 0) {
    if (error) *error = tr("the 3D view has not been shown yet");
    return {};
  }
  auto* surface = static_cast<QOpenGLWindow*>(surface_window());
  surface->makeCurrent();
  GLint max_size = 0;
  surface->context()->functions()->glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_size);
  if (size_px.width() > max_size || size_px.height() > max_size) {
    surface->doneCurrent();
    if (error) *error = tr("%1×%2 is beyond this OpenGL's largest framebuffer, %3 pixels a side")
                            .arg(size_px.width()).arg(size_px.height()).arg(max_size);
    return {};
  }
  QOpenGLFramebufferObjectFormat format;
  format.setAttachment(QOpenGLFramebufferObject::CombinedDepthStencil);
  format.setSamples(4);
  QOpenGLFramebufferObject target(size_px, format);
  if (!target.isValid() || !target.bind()) {
    surface->doneCurrent();
    if (error) *error = tr("no off-screen framebuffer of %1×%2").arg(size_px.width()).arg(size_px.height());
    return {};
  }
  Impl& d = *impl_;
  const double screen_ratio = d.pixel_ratio;
  const int* screen = d.window->GetSize();
  const int screen_w = screen[0], screen_h = screen[1];
  // Lines and text as thick, against the image's height, as on the screen against the view's.
  const double scale = screen_ratio * size_px.height() / std::max(1, screen_h);
  for (const auto& layer : d.layers) layer->ScaleForPixelRatio(scale);
  d.window->SetSize(size_px.width(), size_px.height());
  for (const auto& layer : d.layers) {
    while (layer->RefineStep()) {
    }  // the whole cloud: a figure is never coarse
  }
  d.window->SetIsCurrent(true);
  vtkOpenGLState* state = d.window->GetState();
  state->Reset();
  state->Push();
  d.renderer->ResetCameraClippingRange();
  d.window->Render();
  state->Pop();
  QImage image = target.toImage();
  target.release();
  d.window->SetSize(screen_w, screen_h);
  for (const auto& layer : d.layers) layer->ScaleForPixelRatio(screen_ratio);
  surface->doneCurrent();
  RequestRender();  // the screen's own size again
  return image.convertToFormat(QImage::Format_RGB32);
}

}  // namespace perch::ui
