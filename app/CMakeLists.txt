# Thin mains: the CLI and the GUI both drive the engine's Pipeline.
add_executable(perch perch_main.cc cli_support.cc config_command.cc validate_command.cc
  simulate_command.cc import_command.cc stereo_command.cc replay_command.cc table2_command.cc
  plan_command.cc fly_command.cc table1_command.cc vehicle_cli.cc export_command.cc link_commands.cc bench_command.cc)
target_link_libraries(perch PRIVATE perch::vehicle perch::pipeline perch::session perch::sim perch::stereo CLI11::CLI11 nlohmann_json::nlohmann_json)
add_dependencies(perch perch_scenarios)
perch_set_warnings(perch)
install(TARGETS perch RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(PERCH_BUILD_GUI)
  add_executable(perch-gui perch_gui_main.cc gui_benchmark.cc gui_benchmark.h)
  target_link_libraries(perch-gui PRIVATE perch_ui Qt6::Widgets)
  perch_set_warnings(perch-gui)
  install(TARGETS perch-gui RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
