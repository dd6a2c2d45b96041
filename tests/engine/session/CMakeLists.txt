perch_test(session_test SOURCES camera_test.cc session_test.cc session_blocks_test.cc image_io_test.cc image_codecs_test.cc importers_test.cc calibration_file_test.cc
  LIBS perch::session nlohmann_json::nlohmann_json opencv_calib3d opencv_imgcodecs)
# The real data beside the repository (read in place, never copied): ../shared/data.
target_compile_definitions(session_test PRIVATE
  PERCH_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
