# The scenario definitions are data: copied beside the executables (build/share/perch/scenarios)
# so `perch simulate NAME` finds them in the build tree, and installed to share/perch/scenarios.
file(GLOB PERCH_SCENARIOS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/scenarios/*.json")
set(PERCH_SCENARIO_BUILD_DIR "${CMAKE_BINARY_DIR}/share/perch/scenarios")
set(copied)
foreach(file ${PERCH_SCENARIOS})
  get_filename_component(name "${file}" NAME)
  add_custom_command(OUTPUT "${PERCH_SCENARIO_BUILD_DIR}/${name}"
    COMMAND ${CMAKE_COMMAND} -E copy_if_different "${file}" "${PERCH_SCENARIO_BUILD_DIR}/${name}"
    DEPENDS "${file}")
  list(APPEND copied "${PERCH_SCENARIO_BUILD_DIR}/${name}")
endforeach()
add_custom_target(perch_scenarios ALL DEPENDS ${copied})
install(FILES ${PERCH_SCENARIOS} DESTINATION ${CMAKE_INSTALL_DATADIR}/perch/scenarios)
