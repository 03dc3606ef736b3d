ibvs_add_test(test_camera_effects
  SOURCES test_noise_exposure.cpp test_blur.cpp test_frame_delay_line.cpp test_distortion.cpp
  LIBS ibvs_camera_effects ibvs_test_support LABELS unit)
