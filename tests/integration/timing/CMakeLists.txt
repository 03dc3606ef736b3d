ibvs_add_test(test_timing SOURCES test_timing.cpp LIBS ibvs_io ibvs_sim LABELS integration)
target_compile_definitions(test_timing PRIVATE IBVS_TEST_TIMING_DIR="${CMAKE_CURRENT_BINARY_DIR}/work")
