# GUI tests run in a real window under a virtual X server (xvfb-run -a picks a free display).
# A 24-bit screen: Mesa's software OpenGL needs a TrueColor visual.
find_program(PERCH_XVFB_RUN xvfb-run)
if(PERCH_XVFB_RUN)
  set(PERCH_GUI_TEST_WRAPPER ${PERCH_XVFB_RUN} -a -s "-screen 0 1920x1200x24")
else()
  message(STATUS "xvfb-run not found: GUI tests need an existing DISPLAY")
  set(PERCH_GUI_TEST_WRAPPER "")
endif()

# perch_gui_test(NAME SOURCES ... [SERIAL_FILTER PATTERN] [TIMEOUT S]): one CTest test per GoogleTest case,
# each under its own Xvfb. Cases matching SERIAL_FILTER run with nothing else beside them (timing
# measurements: a test sharing the 2 cores with another replay measures the neighbour).
function(perch_gui_test name)
  cmake_parse_arguments(ARG "" "SERIAL_FILTER;TIMEOUT" "SOURCES;LIBS" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 180)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gmock)
  target_include_directories(${name} PRIVATE "${PROJECT_SOURCE_DIR}")
  set_target_properties(${name} PROPERTIES AUTOMOC ON)
  perch_set_warnings(${name})
  # GoogleTest's discovery and every test it adds run through the target's emulator: here the
  # xvfb-run wrapper. Discovery at test time, so building needs no X server.
  set_target_properties(${name} PROPERTIES CROSSCOMPILING_EMULATOR "${PERCH_GUI_TEST_WRAPPER}")
  # One X server at a time: two `xvfb-run -a` started together can pick the same display.
  set(filter "*")
  if(ARG_SERIAL_FILTER)
    set(filter "-${ARG_SERIAL_FILTER}")
    gtest_discover_tests(${name}
      TEST_PREFIX "gui."
      TEST_FILTER "${ARG_SERIAL_FILTER}"
      PROPERTIES LABELS "gui" TIMEOUT ${ARG_TIMEOUT} RUN_SERIAL TRUE
      DISCOVERY_TIMEOUT 60
      DISCOVERY_MODE PRE_TEST)
  endif()
  gtest_discover_tests(${name}
    TEST_PREFIX "gui."
    TEST_FILTER "${filter}"
    PROPERTIES LABELS "gui" TIMEOUT ${ARG_TIMEOUT} RESOURCE_LOCK x_display
    DISCOVERY_TIMEOUT 60
    DISCOVERY_MODE PRE_TEST)
endfunction()

perch_gui_test(gui_smoke_test SOURCES gui_smoke_test.cc LIBS Qt6::Gui GTest::gtest_main)
target_compile_definitions(gui_smoke_test PRIVATE PERCH_GUI_PATH="$<TARGET_FILE:perch-gui>"
  PERCH_CLI_PATH="$<TARGET_FILE:perch>")
add_dependencies(gui_smoke_test perch-gui perch)

perch_gui_test(main_window_test SOURCES main_window_test.cc gui_test_main.cc
  LIBS perch_ui perch::sim Qt6::Test)
target_compile_definitions(main_window_test PRIVATE
  PERCH_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sessions/scenarios")

perch_gui_test(image_view_test SOURCES image_view_test.cc gui_test_main.cc LIBS perch_ui Qt6::Test)

perch_gui_test(replay_window_test SOURCES replay_window_test.cc gui_test_main.cc
  LIBS perch_ui perch::sim Qt6::Test SERIAL_FILTER "*NeverStalls*")
target_compile_definitions(replay_window_test PRIVATE
  PERCH_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sessions/scenarios"
  PERCH_TEST_CACHE_DIR="${CMAKE_CURRENT_BINARY_DIR}/sessions")

perch_gui_test(run_and_jobs_test SOURCES run_and_jobs_test.cc gui_test_main.cc
  LIBS perch_ui perch::sim Qt6::Test nlohmann_json::nlohmann_json)
target_compile_definitions(run_and_jobs_test PRIVATE
  PERCH_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sessions/scenarios"
  PERCH_TEST_CACHE_DIR="${CMAKE_CURRENT_BINARY_DIR}/sessions"
  PERCH_CLI_PATH="$<TARGET_FILE:perch>"
  PERCH_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
add_dependencies(run_and_jobs_test perch)

perch_gui_test(planning_window_test SOURCES planning_window_test.cc gui_test_main.cc
  LIBS perch_ui perch::sim Qt6::Test)
target_compile_definitions(planning_window_test PRIVATE
  PERCH_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sessions/scenarios"
  PERCH_TEST_CACHE_DIR="${CMAKE_CURRENT_BINARY_DIR}/sessions")

# A closed-loop flight in the window (about a minute) beside perch table1 flying the same seed.
perch_gui_test(flight_window_test SOURCES flight_window_test.cc gui_test_main.cc
  LIBS perch_ui perch::sim Qt6::Test TIMEOUT 600)
target_compile_definitions(flight_window_test PRIVATE
  PERCH_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sessions/scenarios"
  PERCH_CLI_PATH="$<TARGET_FILE:perch>")
add_dependencies(flight_window_test perch)

# The export dialog, and its upload to the Node.js MAVLink test vehicle (tests/peers).
perch_gui_test(export_window_test SOURCES export_window_test.cc gui_test_main.cc
  LIBS perch_ui perch::sim perch::vehicle Qt6::Test nlohmann_json::nlohmann_json)
target_compile_definitions(export_window_test PRIVATE
  PERCH_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sessions/scenarios"
  PERCH_TEST_CACHE_DIR="${CMAKE_CURRENT_BINARY_DIR}/sessions"
  PERCH_PEER_VEHICLE_JS="${PROJECT_SOURCE_DIR}/tests/peers/mavlink-vehicle/vehicle.js"
  PERCH_PEER_NODE_MODULES="${CMAKE_BINARY_DIR}/peers/mavlink-vehicle/node_modules")

# The frame records the replay window caches, against the landing maps they were made of (no
# window: a plain unit test).
perch_test(frame_record_test SOURCES frame_record_test.cc LIBS perch_ui perch::sim)
target_compile_definitions(frame_record_test PRIVATE
  PERCH_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sessions/scenarios"
  PERCH_TEST_CACHE_DIR="${CMAKE_CURRENT_BINARY_DIR}/sessions")
