perch_engine_module(core
  SOURCES status.cc log.cc options.cc file_util.cc staged_folder.cc
  PUBLIC_DEPS Threads::Threads Eigen3::Eigen
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
