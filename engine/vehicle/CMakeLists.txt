perch_engine_module(vehicle
  SOURCES flight_path.cc vehicle_frame.cc export_source.cc export_checks.cc mission.cc setpoint_files.cc
          mission_files.cc exporter.cc mavlink_frame.cc mavlink_messages.cc
          mavlink_link.cc mission_upload.cc setpoint_stream.cc
  PUBLIC_DEPS perch::core perch::session perch::planning perch::pipeline Eigen3::Eigen
  PRIVATE_DEPS nlohmann_json::nlohmann_json yaml-cpp PkgConfig::GeographicLib)
