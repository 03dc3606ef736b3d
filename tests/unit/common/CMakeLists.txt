ibvs_add_test(test_frames SOURCES test_frames.cpp LIBS ibvs_common LABELS unit)
