perch_engine_module(stereo
  SOURCES block_matcher.cc local_variance.cc block_matcher_options.cc disparity_filters.cc disparity_fusion.cc motion_estimator.cc scale_filter.cc tracker.cc stereo_frontend.cc stereo_frontend_photo.cc stereo_frontend_survey.cc photo_set.cc survey_adjustment.cc point_cloud.cc display_cloud.cc stereo_report.cc
  PUBLIC_DEPS perch::session opencv_core nlohmann_json::nlohmann_json
  PRIVATE_DEPS opencv_imgproc opencv_calib3d opencv_video opencv_features2d)
