perch_engine_module(pipeline
  SOURCES pipeline_options.cc
  PUBLIC_DEPS perch::core)
