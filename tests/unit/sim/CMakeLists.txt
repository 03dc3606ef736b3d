ibvs_add_test(test_scenario SOURCES test_scenario.cpp LIBS ibvs_sim LABELS unit)
