# The Qt 6 widgets library behind perch-gui. It only observes the engine (design.md).
set(CMAKE_AUTOMOC ON)
set(CMAKE_AUTORCC ON)

add_library(perch_ui STATIC
  main_window.cc main_window.h
  vtk_view.cc vtk_view.h
  frame_record.cc frame_record.h
  pipeline_worker.cc pipeline_worker.h
  process_tuning.cc process_tuning.h
  theme.cc theme.h
  timeline.cc timeline.h
  workspace.cc workspace.h
  image_view.cc image_view.h
  log_panel.cc log_panel.h
  parameters_panel.cc parameters_panel.h
  perch.qrc)
target_include_directories(perch_ui PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(perch_ui
  PUBLIC perch::pipeline perch::session Qt6::Widgets Qt6::OpenGLWidgets
  PRIVATE Qt6::OpenGL ${VTK_LIBRARIES})
perch_set_warnings(perch_ui)
# VTK's module system needs to see every target that includes VTK headers.
vtk_module_autoinit(TARGETS perch_ui MODULES ${VTK_LIBRARIES})
