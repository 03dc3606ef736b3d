ibvs_add_test(test_camera_effects
  SOURCES test_noise_exposure.cpp test_pixel_noise.cpp test_blur.cpp test_frame_delay_line.cpp
          test_distortion.cpp
  LIBS ibvs_camera_effects ibvs_test_support LABELS unit)
# The scalar reference of the noise must round like pixel_noise.cpp (no fused multiply-add).
set_source_files_properties(test_pixel_noise.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
