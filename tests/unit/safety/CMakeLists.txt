ibvs_add_test(test_safety SOURCES test_safety_monitor.cpp test_contacts.cpp
              LIBS ibvs_safety ibvs_plant LABELS unit)
