# The Qt 6 widgets library behind perch-gui. It only observes the engine (design.md).
set(CMAKE_AUTOMOC ON)
set(CMAKE_AUTORCC ON)

add_library(perch_ui STATIC
  main_window.cc main_window_menus.cc main_window_planning.cc main_window.h
  replay_controller.cc replay_controller.h
  workspace_controller.cc workspace_controller.h
  session_dialogs.cc session_dialogs.h flight_dialog.cc flight_dialog.h
  image_dock.cc image_dock.h
  layers_dock.cc layers_dock.h
  site_dock.cc site_dock.h
  vtk_view.cc vtk_view_image.cc vtk_view.h vtk_view_impl.h scene_layer.h
  layers/registry.cc layers/vtk_support.cc layers/vtk_support.h
  layers/cloud_layer.cc layers/voxel_layer.cc layers/field_layer.cc layers/candidates_layer.cc
  layers/site_layer.cc layers/interest_layer.cc layers/camera_layer.cc layers/path_layer.cc
  layers/grid_layer.cc layers/trajectory_layer.cc layers/footprints_layer.cc layers/terminal_box_layer.cc
  layers/neighbourhoods_layer.cc layers/violations_layer.cc
  export_dialog.cc export_dialog.h vehicle_link.cc vehicle_link.h
  plan_preview.cc plan_preview.h planning_worker.cc planning_worker.h planning_controller.cc planning_controller.h
  planning_edit.cc planning_edit.h objective_panel.cc objective_panel.h information_chart.cc information_chart.h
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
  PUBLIC perch::pipeline perch::session perch::sim perch::vehicle Qt6::Widgets Qt6::OpenGLWidgets
  PRIVATE Qt6::OpenGL Qt6::Svg ${VTK_LIBRARIES})
perch_set_warnings(perch_ui)
# VTK's module system needs to see every target that includes VTK headers.
vtk_module_autoinit(TARGETS perch_ui MODULES ${VTK_LIBRARIES})
