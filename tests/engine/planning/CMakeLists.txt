perch_test(planning_test SOURCES trajectory_test.cc sensor_model_test.cc plan_problem_test.cc planner_test.cc
  LIBS perch::planning perch::pipeline perch::sim perch::field perch::core opencv_core)
target_compile_definitions(planning_test PRIVATE
  PERCH_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sessions/scenarios")
