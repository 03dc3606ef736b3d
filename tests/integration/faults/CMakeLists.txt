ibvs_add_test(test_faults SOURCES test_faults.cpp LIBS ibvs_io ibvs_sim nlohmann_json::nlohmann_json
              LABELS integration)
