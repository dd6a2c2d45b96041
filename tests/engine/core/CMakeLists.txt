perch_test(core_test
  SOURCES status_test.cc log_test.cc options_test.cc file_util_test.cc atomic_write_fault_test.cc cancel_test.cc progress_test.cc staged_folder_test.cc serial_worker_test.cc statistics_test.cc radix_sort_test.cc
  LIBS perch::core)
