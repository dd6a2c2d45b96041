perch_test(stereo_test SOURCES block_matcher_test.cc local_variance_test.cc motion_estimator_test.cc point_cloud_test.cc display_cloud_test.cc scale_filter_test.cc tracker_test.cc pair_selection_test.cc disparity_fusion_test.cc photo_set_test.cc survey_adjustment_test.cc
  LIBS perch::stereo perch::sim perch::pcl opencv_calib3d opencv_imgcodecs opencv_imgproc)
target_compile_definitions(stereo_test PRIVATE PERCH_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sessions/scenarios"
  PERCH_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
