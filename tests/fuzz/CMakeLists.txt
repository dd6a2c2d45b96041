# The libFuzzer targets: the MAVLink parser's and the PNG decoder's. The project builds with g++,
# libFuzzer needs clang: each target is built by its own script (clang-14 from
# packaging/install-deps.sh; shared steps in fuzz_lib.sh). In the suite each replays its
# regression inputs and fuzzes for 20 s; a longer run is the same script with more seconds
# (issue 18 asked for 600 of the MAVLink parser).
add_test(NAME mavlink_parser_fuzz
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/run_mavlink_fuzz.sh" 20 "${CMAKE_CURRENT_BINARY_DIR}/mavlink_fuzz")
set_tests_properties(mavlink_parser_fuzz PROPERTIES LABELS "fuzz" TIMEOUT 600)
add_test(NAME png_decode_fuzz
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/run_png_fuzz.sh" 20 "${CMAKE_CURRENT_BINARY_DIR}/png_fuzz")
set_tests_properties(png_decode_fuzz PROPERTIES LABELS "fuzz" TIMEOUT 600)
