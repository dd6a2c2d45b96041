perch_test(perch_cli_test SOURCES perch_cli_test.cc replay_command_test.cc plan_command_test.cc export_command_test.cc LIBS perch::core perch::session opencv_imgcodecs)
target_compile_definitions(perch_cli_test PRIVATE PERCH_CLI_PATH="$<TARGET_FILE:perch>"
  PERCH_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
add_dependencies(perch_cli_test perch)
