perch_test(perch_cli_test SOURCES perch_cli_test.cc replay_command_test.cc plan_command_test.cc export_command_test.cc vehicle_link_test.cc bench_command_test.cc
  LIBS perch::vehicle perch::core perch::session opencv_imgcodecs)
target_compile_definitions(perch_cli_test PRIVATE PERCH_CLI_PATH="$<TARGET_FILE:perch>"
  PERCH_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
  PERCH_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sessions/scenarios"
  PERCH_TEST_CACHE_DIR="${CMAKE_BINARY_DIR}/test-cache"
  # The MAVLink vehicle peer and its npm packages (packaging/install-test-peers.sh puts them there).
  PERCH_PEER_VEHICLE_JS="${PROJECT_SOURCE_DIR}/tests/peers/mavlink-vehicle/vehicle.js"
  PERCH_PEER_NODE_MODULES="${CMAKE_BINARY_DIR}/peers/mavlink-vehicle/node_modules")
add_dependencies(perch_cli_test perch)
