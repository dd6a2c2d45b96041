perch_engine_module(landing
  SOURCES landing_map.cc landing_map_render.cc kernel_statistics.cc hole_filling.cc square_extremes.cc
          landing_evaluation.cc landing_report.cc chamfer_distance.cc
  PUBLIC_DEPS perch::stereo perch::session opencv_core
  PRIVATE_DEPS opencv_imgproc)
# The per-pixel loops vectorise only when sqrt need not set errno and float compares need not
# trap (the engine reads neither).
target_compile_options(perch_landing PRIVATE -fno-math-errno -fno-trapping-math)
