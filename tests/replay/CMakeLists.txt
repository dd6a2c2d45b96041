perch_test(replay_test SOURCES replay_test.cc frame_loop_test.cc pipelined_test.cc LIBS perch::pipeline perch::sim nlohmann_json::nlohmann_json)
target_compile_definitions(replay_test PRIVATE PERCH_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sessions/scenarios")
