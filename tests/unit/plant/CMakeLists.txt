ibvs_add_test(test_plant SOURCES test_plant.cpp LIBS ibvs_plant LABELS unit)
