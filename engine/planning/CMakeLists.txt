perch_engine_module(planning
  SOURCES trajectory.cc planning_options.cc sensor_model.cc objectives.cc feasibility.cc plan_problem.cc planner.cc plan_json.cc
  PUBLIC_DEPS perch::core perch::session perch::field Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE_DEPS perch::nlopt)
