perch_test(field_test SOURCES field_test.cc snapshot_test.cc field_io_test.cc height_grid_test.cc
  LIBS perch::field perch::landing perch::core opencv_core)
