// VtkView's insides, shared by its .cc files (vtk_view.cc: the bridge and the layers;
// vtk_view_image.cc: images at a chosen size). Not for anything else to include.
#pragma once

#include <memory>
#include <vector>

#include <QElapsedTimer>
#include <QPoint>
#include <QTimer>

#include <vtkCellPicker.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkGenericRenderWindowInteractor.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkNew.h>
#include <vtkProp.h>
#include <vtkRenderer.h>

#include "ui/scene_layer.h"
#include "ui/vtk_view.h"

namespace perch::ui {

struct VtkView::Impl {
  vtkNew<vtkGenericOpenGLRenderWindow> window;
  vtkNew<vtkRenderer> renderer;
  vtkNew<vtkGenericRenderWindowInteractor> interactor;
  vtkNew<vtkInteractorStyleTrackballCamera> style;
  vtkNew<vtkCellPicker> picker;
  std::vector<std::unique_ptr<SceneLayer>> layers = MakeSceneLayers();
  std::vector<vtkProp*> warm_up;  // owned by their layers; on the renderer for the first frame
  bool replay_running = false;  // coarse until it ends, whatever the pauses
  QTimer* settle = nullptr;     // single shot, kSettleMs after the last change: then refine
  QTimer* refine = nullptr;     // a refine step per tick
  bool paint_pending = false;   // an update() not yet painted
  QTimer* replay_paint = nullptr;  // single shot: while a replay runs, the next paint (RequestRender)
  QElapsedTimer paint_clock;       // from the last paint's start
  double last_paint_ms = 0;        // its render and swap, milliseconds
  double pixel_ratio = 1.0;     // framebuffer pixels per logical pixel
  QPoint press_position;
  bool dragged = false;
  bool camera_moved = false;  // by the analyst (a drag or the wheel) since the last fit
  int frames_rendered = 0;
  VehicleOptions vehicle;  // the one the layers were last shown
};

}  // namespace perch::ui
