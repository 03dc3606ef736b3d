ibvs_add_test(test_control
  SOURCES test_mixer.cpp test_attitude_pd.cpp test_input_transform.cpp test_fov_adjustment.cpp
  LIBS ibvs_control
  LABELS unit)
