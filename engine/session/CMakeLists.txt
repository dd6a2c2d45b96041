find_package(ZLIB REQUIRED)  # CRC-32 of PNG chunks
perch_engine_module(session
  SOURCES camera.cc session.cc session_blocks.cc vehicle_options.cc mission_options.cc export_options.cc json_reader.cc image_io.cc image_codecs.cc session_writer.cc ground_truth_images.cc geodetic_frame.cc calibration_file.cc
          import_euroc.cc import_images.cc
  PUBLIC_DEPS perch::core opencv_core
  PRIVATE_DEPS nlohmann_json::nlohmann_json PNG::PNG JPEG::JPEG ZLIB::ZLIB yaml-cpp exiv2lib
               PkgConfig::GeographicLib PkgConfig::libdeflate)
