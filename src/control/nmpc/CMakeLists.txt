# ibvs_nmpc: nonlinear MPC of the outer loop (3.18)–(3.26), condensed NLP solved by Ipopt.
add_library(ibvs_nmpc dense_kkt_solver.cpp nmpc_model.cpp nmpc_params.cpp nmpc_problem.cpp nmpc_solver.cpp visibility.cpp)
target_link_libraries(ibvs_nmpc PUBLIC ibvs_common PkgConfig::IPOPT)
# Ipopt's headers are third-party: include them as system headers (no warnings under -Werror).
target_include_directories(ibvs_nmpc SYSTEM PRIVATE ${IPOPT_INCLUDE_DIRS})
