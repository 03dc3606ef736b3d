add_test(NAME plot_run COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_plot_run.sh $<TARGET_FILE:ibvs>
                               ${CMAKE_CURRENT_BINARY_DIR}/work)
set_tests_properties(plot_run PROPERTIES LABELS integration)

add_test(NAME plot_batch COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_plot_batch.sh $<TARGET_FILE:ibvs>
                                 ${CMAKE_CURRENT_BINARY_DIR}/work_batch)
set_tests_properties(plot_batch PROPERTIES LABELS integration)

# scripts/mc_report.py on fabricated batch folders (no simulation): Wilson interval, outcome
# counts, paired table, failure gallery ranking and re-run commands, bad input.
add_test(NAME mc_report COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_mc_report.py
                                ${CMAKE_CURRENT_BINARY_DIR}/work_mc_report)
set_tests_properties(mc_report PROPERTIES LABELS integration)

# scripts/latency_report.py on fabricated batch folders (no simulation): factor detection and
# order, success counts with Wilson intervals, settle quantiles, tolerable values, outcomes.
add_test(NAME latency_report COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_latency_report.py
                                     ${CMAKE_CURRENT_BINARY_DIR}/work_latency_report)
set_tests_properties(latency_report PROPERTIES LABELS integration)
