# ibvs_estimation: velocity estimators (observer.type): the high-gain observer (3.1)-(3.11), its
# delay-compensated form, and the IMU-aided Kalman filter on (2.28), (3.2).
add_library(ibvs_estimation high_gain_observer.cpp delay_compensated_hgo.cpp feature_ekf.cpp acceleration_disturbance.cpp)
target_link_libraries(ibvs_estimation PUBLIC ibvs_common)
