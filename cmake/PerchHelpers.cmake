# Helpers shared by every Perch target.

# ccache halves rebuild times on the 2-core machines this project is built on.
find_program(PERCH_CCACHE ccache)
if(PERCH_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_C_COMPILER_LAUNCHER "${PERCH_CCACHE}")
  set(CMAKE_CXX_COMPILER_LAUNCHER "${PERCH_CCACHE}")
endif()

function(perch_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wno-unused-parameter)
  if(PERCH_WARNINGS_AS_ERRORS)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# perch_engine_module(NAME SOURCES ... PUBLIC_DEPS ... PRIVATE_DEPS ...)
# One static library per engine folder, named perch_<folder>. Headers are included as
# "engine/<folder>/<file>.h" from the repository root.
function(perch_engine_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(perch_${name} STATIC ${ARG_SOURCES})
  add_library(perch::${name} ALIAS perch_${name})
  target_include_directories(perch_${name} PUBLIC
    "${PROJECT_SOURCE_DIR}" "${PROJECT_BINARY_DIR}/generated")
  target_link_libraries(perch_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  perch_set_warnings(perch_${name})
endfunction()
