# Google Benchmark programs: run by hand or by the evaluation scripts, never as timed asserts.
#   build/bin/perch_bench --benchmark_repetitions=9 --benchmark_report_aggregates_only=true
add_executable(perch_bench core_bench.cc feature_bench.cc field_bench.cc photo_set_bench.cc landing_bench.cc planning_bench.cc sim_bench.cc stereo_bench.cc)
target_include_directories(perch_bench PRIVATE "${PROJECT_SOURCE_DIR}")
target_link_libraries(perch_bench PRIVATE perch::pipeline perch::planning perch::field perch::landing perch::sim perch::stereo opencv_imgcodecs opencv_calib3d opencv_features2d
  benchmark::benchmark benchmark::benchmark_main)
target_compile_definitions(perch_bench PRIVATE
  PERCH_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sessions/scenarios")
perch_set_warnings(perch_bench)
# A smoke run keeps the benchmarks compiling and working; it measures nothing (the 10,000-frame
# field stream is left to the measurements: its 1,000-frame run exercises the same code; so are
# the front end's fused and all-core variants: its 150 frames on one thread exercise the flight).
add_test(NAME bench.smoke COMMAND perch_bench --benchmark_min_time=0.001 --benchmark_filter=-FieldStream/10000|StereoFrontEnd/1/2|StereoFrontEnd/2/0)
set_tests_properties(bench.smoke PROPERTIES LABELS "bench")
# The whole-process baseline of perch stereo (tests/bench/stereo_process_timing.sh).
add_executable(perch_stereobm_program stereobm_program.cc)
target_link_libraries(perch_stereobm_program PRIVATE opencv_core opencv_imgcodecs opencv_calib3d)
perch_set_warnings(perch_stereobm_program)
