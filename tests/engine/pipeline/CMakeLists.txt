perch_test(pipeline_test SOURCES pipeline_options_test.cc closed_loop_test.cc aim_request_test.cc real_flight_test.cc
  LIBS perch::pipeline nlohmann_json::nlohmann_json)
target_compile_definitions(pipeline_test PRIVATE
  PERCH_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sessions/scenarios"
  PERCH_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
