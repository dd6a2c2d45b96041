perch_engine_module(pipeline
  SOURCES pipeline_options.cc pipeline.cc pipeline_snapshots.cc run_report.cc real_checks.cc orthophoto.cc run_result.cc stereo_evaluation.cc
    emulated_perception.cc closed_loop.cc flight_report.cc run_planning.cc bench.cc
  PUBLIC_DEPS perch::core perch::session perch::stereo perch::landing perch::field perch::planning perch::sim
  PRIVATE_DEPS nlohmann_json::nlohmann_json opencv_imgproc opencv_calib3d opencv_video)
