# The MAVLink parser's libFuzzer target. The project builds with g++, libFuzzer needs clang: the
# target is built by its own script (clang-14 from packaging/install-deps.sh). In the suite it
# replays the regression inputs and fuzzes for 20 s; the issue's 10-minute run is the same script
# with 600 (tests/fuzz/run_mavlink_fuzz.sh).
add_test(NAME mavlink_parser_fuzz
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/run_mavlink_fuzz.sh" 20 "${CMAKE_CURRENT_BINARY_DIR}/mavlink_fuzz")
set_tests_properties(mavlink_parser_fuzz PROPERTIES LABELS "fuzz" TIMEOUT 600)
