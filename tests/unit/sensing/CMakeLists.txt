ibvs_add_test(test_sensing SOURCES test_imu.cpp test_imu_history.cpp test_camera_sensor.cpp test_planar_shadow.cpp LIBS ibvs_sensing ibvs_plant LABELS unit)
