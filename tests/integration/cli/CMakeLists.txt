add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.sh $<TARGET_FILE:ibvs>
                                ${CMAKE_CURRENT_BINARY_DIR}/work)
set_tests_properties(cli PROPERTIES LABELS integration)

# Every key that `ibvs resolve` prints is documented in scenarios/README.md.
add_test(NAME scenario_keys_documented
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_scenario_keys.sh $<TARGET_FILE:ibvs>
                      ${CMAKE_SOURCE_DIR}/scenarios/README.md)
set_tests_properties(scenario_keys_documented PROPERTIES LABELS integration)
