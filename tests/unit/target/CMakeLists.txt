ibvs_add_test(test_target_motion
  SOURCES test_target_motion.cpp
  LIBS ibvs_target
  LABELS unit)
