ibvs_add_test(test_vision SOURCES test_blob_extractor.cpp test_find_rectangle.cpp LIBS ibvs_vision LABELS unit)
