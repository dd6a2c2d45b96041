perch_test(pipeline_test SOURCES pipeline_options_test.cc LIBS perch::pipeline)
