# ibvs_safety: the safety monitor — contact classification (crash vs commanded touchdown),
# altitude floor, fly-away bounds; knows nothing of MuJoCo (contacts come in as plain data).
add_library(ibvs_safety safety_monitor.cpp)
target_link_libraries(ibvs_safety PUBLIC ibvs_common)
