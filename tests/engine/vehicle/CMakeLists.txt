perch_test(vehicle_test SOURCES export_checks_test.cc export_files_test.cc export_source_test.cc mavlink_test.cc
  LIBS perch::vehicle perch::pipeline perch::core nlohmann_json::nlohmann_json)
