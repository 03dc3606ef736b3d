add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.sh $<TARGET_FILE:ibvs>
                                ${CMAKE_CURRENT_BINARY_DIR}/work)
set_tests_properties(cli PROPERTIES LABELS integration)
