# ibvs_estimation: high-gain velocity observer (3.1)-(3.11).
add_library(ibvs_estimation high_gain_observer.cpp)
target_link_libraries(ibvs_estimation PUBLIC ibvs_common)
