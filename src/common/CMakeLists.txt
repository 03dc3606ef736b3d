add_library(ibvs_common frames.cpp camera_model.cpp signals.cpp)
target_link_libraries(ibvs_common PUBLIC Eigen3::Eigen)
