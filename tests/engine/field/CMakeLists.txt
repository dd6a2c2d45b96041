perch_test(field_test SOURCES field_test.cc snapshot_test.cc
  LIBS perch::field perch::landing perch::core opencv_core)
