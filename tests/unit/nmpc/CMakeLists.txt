ibvs_add_test(test_nmpc SOURCES test_dense_kkt_solver.cpp test_nmpc_model.cpp test_nmpc_problem.cpp test_nmpc_solver.cpp test_nmpc_visibility_solver.cpp
              LIBS ibvs_nmpc LABELS unit)
