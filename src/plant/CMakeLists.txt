# ibvs_plant: the MuJoCo quadrotor — the only code that touches mjData for dynamics.
add_library(ibvs_plant plant.cpp mujoco_support.cpp)
target_link_libraries(ibvs_plant PUBLIC ibvs_common mujoco::mujoco)
