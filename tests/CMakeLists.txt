# Tests mirror engine/ and ui/: tests/engine/<module>/<unit>_test.cc, tests/ui, tests/app.
# Each GoogleTest case is its own CTest test (gtest_discover_tests).

# perch_test(NAME SOURCES ... LIBS ... [LABELS ...])
function(perch_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gmock GTest::gtest_main)
  target_include_directories(${name} PRIVATE "${PROJECT_SOURCE_DIR}")
  perch_set_warnings(${name})
  set(labels unit ${ARG_LABELS})
  gtest_discover_tests(${name} PROPERTIES LABELS "${labels}" DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(engine)
add_subdirectory(app)
add_subdirectory(replay)
if(PERCH_BUILD_GUI)
  add_subdirectory(ui)
endif()
add_subdirectory(bench)
add_subdirectory(packaging)
add_subdirectory(fuzz)
