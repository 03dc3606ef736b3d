ibvs_add_test(test_perception SOURCES test_perception.cpp
              LIBS ibvs_sensing ibvs_plant ibvs_vision ibvs_features LABELS integration)
