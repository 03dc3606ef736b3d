# ibvs_calibration: camera calibration on rendered checkerboard images (thesis §4.3.1).
add_library(ibvs_calibration calibration.cpp)
target_link_libraries(ibvs_calibration PUBLIC ibvs_sensing ibvs_plant ibvs_io ${IBVS_OPENCV_LIBS}
                      PRIVATE nlohmann_json::nlohmann_json)
