# ibvs_empc: explicit MPC of the translational subsystem (3.30), §3.6 / §3.8.4: condensed
# mp-QP, critical-region exploration, point location, controller files; own LP/QP solvers; the
# switching rules between the position and the yaw law (yaw_switch).
add_library(ibvs_empc explicit_mpc.cpp lp.cpp mpqp.cpp qp.cpp yaw_switch.cpp)
target_link_libraries(ibvs_empc PUBLIC ibvs_common)
