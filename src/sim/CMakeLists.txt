# ibvs_sim: scenario struct + YAML, and the closed loop (the one place where blocks are wired).
add_library(ibvs_sim scenario.cpp closed_loop.cpp empc_controller.cpp)
target_link_libraries(ibvs_sim PUBLIC ibvs_common ibvs_plant ibvs_sensing ibvs_control ibvs_vision ibvs_features ibvs_estimation ibvs_disturbance ibvs_camera_effects yaml-cpp)
