ibvs_add_test(test_control
  SOURCES test_mixer.cpp test_attitude_pd.cpp test_input_transform.cpp test_fov_adjustment.cpp
          test_supervisor.cpp test_outer_loop_contract.cpp test_lost_target.cpp
          test_disturbance_estimator.cpp
  LIBS ibvs_control ibvs_plugin
  LABELS unit)
ibvs_add_test(test_nmpc_fast_path SOURCES test_nmpc_fast_path.cpp LIBS ibvs_nmpc LABELS unit)
ibvs_add_test(test_nmpc_visibility SOURCES test_nmpc_visibility.cpp LIBS ibvs_nmpc ibvs_features LABELS unit)
