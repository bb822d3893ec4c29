driftflow_add_test(test_centering SOURCES centering_test.cpp checkpoint_test.cpp
  LIBS centering_checkpoint)
