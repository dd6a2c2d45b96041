# Every third-party library comes from Debian 12 packages (packaging/install-deps.sh).
# Only the components Perch uses are requested: Debian's VTK Qt modules and OpenCV's highgui are
# Qt 5 builds and must never end up in a Qt 6 process.

find_package(Threads REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 2.0 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# Image processing only: never highgui (a Qt 5 build in Debian). imgcodecs only for the tests and
# benchmarks (its Debian build loads about a hundred libraries, GDAL's among them): the engine
# reads and writes PNG and JPEG with libpng and libjpeg (engine/session/image_codecs.h).
find_package(OpenCV 4.5 REQUIRED COMPONENTS core imgproc imgcodecs calib3d video)
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
# PCL: the tests read Perch's PLY files with it (the engine writes them itself: a few lines, and
# PCL's I/O would load VTK's libraries into every command). Not find_package(PCL): its config
# finds VTK with its Qt 5 modules, whose versionless Qt::Core target then collides with Qt 6's.
# The three libraries themselves link no Qt.
find_path(PERCH_PCL_INCLUDE_DIR pcl/point_types.h PATH_SUFFIXES pcl-1.13 REQUIRED)
set(PERCH_PCL_LIBRARIES)
foreach(component common filters io)
  find_library(PERCH_PCL_${component} pcl_${component} REQUIRED)
  list(APPEND PERCH_PCL_LIBRARIES ${PERCH_PCL_${component}})
endforeach()
add_library(perch_pcl INTERFACE)
target_include_directories(perch_pcl SYSTEM INTERFACE ${PERCH_PCL_INCLUDE_DIR})
target_link_libraries(perch_pcl INTERFACE ${PERCH_PCL_LIBRARIES} Eigen3::Eigen)
add_library(perch::pcl ALIAS perch_pcl)
find_package(yaml-cpp REQUIRED)  # EuRoC/ASL sensor.yaml
find_package(exiv2 REQUIRED)     # EXIF and XMP of geotagged drone photos
# GeographicLib ships no CMake config in Debian 12, only a pkg-config file.
find_package(PkgConfig REQUIRED)
pkg_check_modules(GeographicLib REQUIRED IMPORTED_TARGET geographiclib)
# libdeflate (MIT): whole-buffer inflate, 1.6 times zlib's, for the frames' 8-bit grey PNGs.
pkg_check_modules(libdeflate REQUIRED IMPORTED_TARGET libdeflate)
# NLopt (the planner's optimiser): Debian 12 ships two CMake configs under one package name
# (nlopt for the C library, nlopt_cxx for the build with StoGO) and find_package may pick either,
# so the C library is found by its pkg-config file and the C++ header, nlopt.hpp (a thin inline
# wrapper over the C API, from libnlopt-cxx-dev), by its path.
pkg_check_modules(NLopt REQUIRED IMPORTED_TARGET nlopt>=2.7)
find_path(PERCH_NLOPT_HPP_DIR nlopt.hpp REQUIRED)
add_library(perch_nlopt INTERFACE)
target_include_directories(perch_nlopt SYSTEM INTERFACE ${PERCH_NLOPT_HPP_DIR})
target_link_libraries(perch_nlopt INTERFACE PkgConfig::NLopt)
add_library(perch::nlopt ALIAS perch_nlopt)

if(PERCH_BUILD_GUI)
  find_package(Qt6 6.4 REQUIRED COMPONENTS Core Gui Widgets OpenGL OpenGLWidgets Svg)
  if(PERCH_BUILD_TESTS)
    find_package(Qt6 6.4 REQUIRED COMPONENTS Test)
  endif()
  # Rendering only: no GUISupportQt / RenderingQt (Qt 5 builds in Debian).
  find_package(VTK 9.1 REQUIRED COMPONENTS
    CommonCore CommonDataModel FiltersSources InteractionStyle IOXML
    RenderingCore RenderingOpenGL2 RenderingAnnotation RenderingFreeType)
endif()

if(PERCH_BUILD_TESTS)
  find_package(GTest REQUIRED)
  find_package(benchmark REQUIRED)
  include(GoogleTest)
endif()
