# Batch runs of the smoke sweep through real `ibvs run` processes: count, summary, kill +
# resume, shards + merge. The command prefix in front of `batch`/`merge` is an argument, so the
# same script tests build/ibvs once it has the subcommands (`$<TARGET_FILE:ibvs>`).
add_test(NAME batch
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_batch.sh ${CMAKE_CURRENT_BINARY_DIR}/work
                 ${CMAKE_SOURCE_DIR}/scenarios/sweeps/smoke.yaml
                 $<TARGET_FILE:ibvs>)
set_tests_properties(batch PROPERTIES LABELS integration TIMEOUT 600)

# Two writers on one output folder through real build/ibvs processes: `ibvs run` refused while
# another process holds its folder (exit 2, naming it), a batch leaving a claimed run to its
# writer, two batches on one folder writing each run once.
ibvs_add_test(test_concurrent_writers SOURCES test_concurrent_writers.cpp LIBS ibvs_batch
              LABELS integration)
target_include_directories(test_concurrent_writers PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_compile_definitions(test_concurrent_writers PRIVATE IBVS_EXE="$<TARGET_FILE:ibvs>"
                           IBVS_TEST_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work_concurrent")
add_dependencies(test_concurrent_writers ibvs)
