# Resources: the icon (compiled into perch-gui through ui/perch.qrc, and installed for the desktop
# entry) and the default options, generated from PipelineOptions by the CLI itself so the
# defaults are written down in exactly one place (the option structs).
set(PERCH_DEFAULT_OPTIONS "${CMAKE_BINARY_DIR}/share/perch/default_options.json")
add_custom_command(OUTPUT "${PERCH_DEFAULT_OPTIONS}"
  COMMAND ${CMAKE_COMMAND} -E make_directory "${CMAKE_BINARY_DIR}/share/perch"
  COMMAND perch config --dump-defaults "${PERCH_DEFAULT_OPTIONS}"
  DEPENDS perch
  COMMENT "Writing the default options from PipelineOptions")
add_custom_target(perch_default_options ALL DEPENDS "${PERCH_DEFAULT_OPTIONS}")

install(FILES "${PERCH_DEFAULT_OPTIONS}" DESTINATION ${CMAKE_INSTALL_DATADIR}/perch)
install(FILES icons/perch.svg DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps)
