# Batch runs of the smoke sweep through real `ibvs run` processes: count, summary, kill +
# resume, shards + merge. The command prefix in front of `batch`/`merge` is an argument, so the
# same script tests build/ibvs once it has the subcommands (`$<TARGET_FILE:ibvs>`).
add_test(NAME batch
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_batch.sh ${CMAKE_CURRENT_BINARY_DIR}/work
                 ${CMAKE_SOURCE_DIR}/scenarios/sweeps/smoke.yaml
                 $<TARGET_FILE:ibvs>)
set_tests_properties(batch PROPERTIES LABELS integration TIMEOUT 600)
