# The smoke sweep as a 4-task Slurm job array + merge on a single-node Slurm started by the
# test (scripts/slurm/README.md); exit 77 = skipped (Slurm cannot be installed or started here).
add_test(NAME slurm
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_slurm.sh ${CMAKE_CURRENT_BINARY_DIR}/work
                 ${CMAKE_SOURCE_DIR}/scenarios/sweeps/smoke.yaml
                 ${CMAKE_SOURCE_DIR}/scripts/slurm/submit_sweep.sh
                 $<TARGET_FILE:ibvs>)
set_tests_properties(slurm PROPERTIES LABELS integration SKIP_RETURN_CODE 77 TIMEOUT 900
                                      RUN_SERIAL TRUE)
