perch_engine_module(sim
  SOURCES scene.cc renderer.cc simulator.cc flight_recorder.cc
  PUBLIC_DEPS perch::session
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
