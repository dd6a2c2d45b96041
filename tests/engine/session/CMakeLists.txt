perch_test(session_test SOURCES camera_test.cc session_test.cc image_io_test.cc
  LIBS perch::session nlohmann_json::nlohmann_json opencv_calib3d opencv_imgcodecs)
