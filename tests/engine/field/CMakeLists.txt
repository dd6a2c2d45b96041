perch_test(field_test SOURCES field_test.cc snapshot_test.cc field_io_test.cc height_grid_test.cc
  LIBS perch::field perch::landing perch::core opencv_core)
# The field's .vti read back by VTK's own XML reader (what ParaView uses): with the GUI's VTK.
if(PERCH_BUILD_GUI)
  perch_test(field_vti_test SOURCES field_vti_test.cc LIBS perch::field VTK::IOXML VTK::CommonDataModel)
endif()
