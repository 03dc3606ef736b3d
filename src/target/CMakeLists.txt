# ibvs_target: scripted motion of the target board (constant velocity, waypoints, circle,
# random walk, ship deck): its pose and velocity over time (issue 17).
add_library(ibvs_target target_motion.cpp)
target_link_libraries(ibvs_target PUBLIC ibvs_common ibvs_disturbance)
