# ibvs_sensing: OSMesa off-screen camera rendering through MuJoCo, and the IMU.
add_library(ibvs_sensing renderer.cpp imu.cpp)
target_link_libraries(ibvs_sensing PUBLIC ibvs_common ibvs_plant ${OpenCV_LIBS} PRIVATE PkgConfig::OSMESA)
