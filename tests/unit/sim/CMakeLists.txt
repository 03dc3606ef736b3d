ibvs_add_test(test_sim SOURCES test_scenario.cpp test_command_queue.cpp test_metrics.cpp
              LIBS ibvs_sim LABELS unit)
