ibvs_add_test(test_estimation
  SOURCES test_high_gain_observer.cpp
  LIBS ibvs_estimation ibvs_control
  LABELS unit)
