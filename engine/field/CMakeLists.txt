find_package(octomap REQUIRED)
find_package(ZLIB REQUIRED)  # the field as compressed VTK XML image data
perch_engine_module(field
  SOURCES confidence_field.cc confidence_field_io.cc field_builder.cc height_grid.cc site_selector.cc scene_model.cc field_sampling.cc field_evaluation.cc field_export.cc field_report.cc
  PUBLIC_DEPS perch::core perch::session perch::landing opencv_core Eigen3::Eigen
  PRIVATE_DEPS perch::sim opencv_imgproc ZLIB::ZLIB ${OCTOMAP_LIBRARIES})
target_include_directories(perch_field SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
# The field update's square roots and exponentials without errno: GCC then vectorises the
# per-row square roots (the results are the same, correctly rounded either way).
set_source_files_properties(confidence_field.cc PROPERTIES COMPILE_OPTIONS -fno-math-errno)
