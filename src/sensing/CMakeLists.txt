# ibvs_sensing: the camera sensor (OSMesa rendering through MuJoCo, effects, latency, drops,
# faults) and the IMU (with its faults).
add_library(ibvs_sensing renderer.cpp camera_sensor.cpp imu.cpp)
target_link_libraries(ibvs_sensing PUBLIC ibvs_common ibvs_plant ibvs_camera_effects ${OpenCV_LIBS} PRIVATE PkgConfig::OSMESA)
