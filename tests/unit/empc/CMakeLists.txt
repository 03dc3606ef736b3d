ibvs_add_test(test_empc SOURCES test_lp_qp.cpp test_explicit_mpc.cpp test_yaw_switch.cpp LIBS ibvs_empc LABELS unit)
