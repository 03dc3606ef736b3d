ibvs_add_test(test_batch SOURCES test_sweep.cpp test_summary.cpp LIBS ibvs_batch LABELS unit)
target_compile_definitions(test_batch PRIVATE IBVS_TEST_BATCH_DIR="${CMAKE_CURRENT_BINARY_DIR}/work")
