perch_test(landing_test SOURCES landing_map_test.cc chamfer_distance_test.cc
  LIBS perch::landing perch::core opencv_imgproc)
