# Installation layout and the Debian package (cpack -G DEB from the build folder).
if(PERCH_BUILD_GUI)
  install(FILES perch.desktop DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
endif()

set(CPACK_GENERATOR "DEB")
set(CPACK_PACKAGE_NAME "perch")
set(CPACK_PACKAGE_VENDOR "Perch")
set(CPACK_PACKAGE_CONTACT "Perch developers <perch@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_DEBIAN_PACKAGE_SECTION "science")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
# Runtime dependencies are read off the executables' shared libraries by dpkg-shlibdeps.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# Mesa's software renderer, so perch-gui starts on machines without a GPU driver, and the SVG
# plugin for the icon: both are loaded at run time, so dpkg-shlibdeps cannot see them.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libgl1-mesa-dri, libqt6svg6")
set(CPACK_PACKAGING_INSTALL_PREFIX "/usr")
include(CPack)
