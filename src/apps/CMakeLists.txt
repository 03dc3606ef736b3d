# The `ibvs` command-line tool, built at build/ibvs (contract: src/README.md, "CLI").
add_executable(ibvs ibvs_main.cpp)
target_link_libraries(ibvs PRIVATE ibvs_sim ibvs_regress ibvs_calibration ibvs_batch CLI11::CLI11)
set_target_properties(ibvs PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# Stand-alone front end of `batch` and `merge` (same flags as build/ibvs), e.g. for a batch run
# that drives another build's ibvs (scripts/slurm/README.md).
add_executable(ibvs_batch_driver batch_driver.cpp)
target_link_libraries(ibvs_batch_driver PRIVATE ibvs_batch)
set_target_properties(ibvs_batch_driver PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
