# Perch: a ground station for vision-based rooftop landing of micro air vehicles.
# C is enabled because Debian's VTK config pulls in MPI::MPI_C (see design.md, platform facts).
cmake_minimum_required(VERSION 3.25)
project(perch VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Ground station for vision-based rooftop landing of micro air vehicles")

option(PERCH_BUILD_GUI "Build the Qt 6 GUI (perch-gui) and its tests" ON)
option(PERCH_BUILD_TESTS "Build the unit tests and benchmarks" ON)
option(PERCH_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(PerchHelpers)
include(Dependencies)
include(GNUInstallDirs)

# Every executable lands in build/bin so scripts and tests find them in one place.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")

if(PERCH_BUILD_TESTS)
  enable_testing()
endif()

add_subdirectory(engine)
add_subdirectory(app)
if(PERCH_BUILD_GUI)
  add_subdirectory(ui)
endif()
add_subdirectory(resources)
add_subdirectory(sessions)
if(PERCH_BUILD_TESTS)
  add_subdirectory(tests)
endif()
add_subdirectory(packaging)
