perch_test(sim_test SOURCES scene_test.cc renderer_test.cc simulator_test.cc
  LIBS perch::sim opencv_imgcodecs)
target_compile_definitions(sim_test PRIVATE
  PERCH_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sessions/scenarios")
