perch_engine_module(core
  SOURCES status.cc log.cc options.cc file_util.cc
  PUBLIC_DEPS Threads::Threads
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
