ibvs_add_test(test_camera SOURCES test_camera.cpp LIBS ibvs_sensing ibvs_plant LABELS integration)
