ibvs_add_test(test_estimation
  SOURCES test_high_gain_observer.cpp
  LIBS ibvs_estimation ibvs_control
  LABELS unit)

ibvs_add_test(test_feature_ekf
  SOURCES test_feature_ekf.cpp
  LIBS ibvs_estimation
  LABELS unit)

ibvs_add_test(test_velocity_estimators
  SOURCES test_velocity_estimators.cpp
  LIBS ibvs_estimation
  LABELS unit)

ibvs_add_test(test_acceleration_disturbance
  SOURCES test_acceleration_disturbance.cpp
  LIBS ibvs_estimation
  LABELS unit)
