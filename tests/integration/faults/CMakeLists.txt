ibvs_add_test(test_faults SOURCES test_faults.cpp LIBS ibvs_io ibvs_sim nlohmann_json::nlohmann_json
              LABELS integration)
target_compile_definitions(test_faults PRIVATE IBVS_TEST_FAULTS_DIR="${CMAKE_CURRENT_BINARY_DIR}/work")
