perch_engine_module(landing
  SOURCES landing_map.cc landing_evaluation.cc
  PUBLIC_DEPS perch::stereo perch::session opencv_core
  PRIVATE_DEPS opencv_imgproc)
