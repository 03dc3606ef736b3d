# ibvs_sensing: the camera sensor (OSMesa rendering through MuJoCo, effects, latency, drops,
# faults), the IMU (with its faults) and the onboard velocity sensor.
add_library(ibvs_sensing renderer.cpp planar_shadow.cpp camera_sensor.cpp imu.cpp imu_history.cpp velocity_sensor.cpp)
target_link_libraries(ibvs_sensing PUBLIC ibvs_common ibvs_plant ibvs_camera_effects ${IBVS_OPENCV_LIBS} PRIVATE PkgConfig::OSMESA)
