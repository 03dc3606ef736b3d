add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.sh $<TARGET_FILE:ibvs>
                                ${CMAKE_CURRENT_BINARY_DIR}/work)
set_tests_properties(cli PROPERTIES LABELS integration)

# Every key that `ibvs resolve` prints is documented in scenarios/README.md.
add_test(NAME scenario_keys_documented
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_scenario_keys.sh $<TARGET_FILE:ibvs>
                      ${CMAKE_SOURCE_DIR}/scenarios/README.md)
set_tests_properties(scenario_keys_documented PROPERTIES LABELS integration)

# Every scenario's resolved YAML has each key once (a strict parser accepts it) and resolves to
# itself.
add_test(NAME resolved_yaml_valid
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_resolved_yaml.py
                 $<TARGET_FILE:ibvs> ${CMAKE_SOURCE_DIR}/scenarios ${CMAKE_CURRENT_BINARY_DIR}/work)
set_tests_properties(resolved_yaml_valid PROPERTIES LABELS integration)
