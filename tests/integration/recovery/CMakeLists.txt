ibvs_add_test(test_recovery SOURCES test_recovery.cpp LIBS ibvs_io ibvs_sim nlohmann_json::nlohmann_json
              LABELS integration)
target_compile_definitions(test_recovery PRIVATE IBVS_TEST_RECOVERY_DIR="${CMAKE_CURRENT_BINARY_DIR}/work")
