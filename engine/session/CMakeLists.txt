perch_engine_module(session
  SOURCES camera.cc session.cc json_reader.cc image_io.cc session_writer.cc
  PUBLIC_DEPS perch::core opencv_core
  PRIVATE_DEPS nlohmann_json::nlohmann_json opencv_imgcodecs)
