ibvs_add_test(test_regress SOURCES test_check.cpp test_golden_files.cpp LIBS ibvs_regress LABELS unit)
target_compile_definitions(test_regress PRIVATE IBVS_TEST_REGRESS_DIR="${CMAKE_CURRENT_BINARY_DIR}/work")
