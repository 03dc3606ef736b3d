# Regression gate: each golden file runs a (reduced-resolution) scenario through
# `ibvs regress` and checks its metrics under named tolerances (tests/regression/README.md).
file(GLOB IBVS_GOLDEN_FILES ${CMAKE_CURRENT_SOURCE_DIR}/golden/*.json)
foreach(golden ${IBVS_GOLDEN_FILES})
  get_filename_component(name ${golden} NAME_WE)
  add_test(NAME regress_${name}
           COMMAND $<TARGET_FILE:ibvs> regress ${golden} --out ${CMAKE_CURRENT_BINARY_DIR}/runs)
  set_tests_properties(regress_${name} PROPERTIES LABELS regression)
endforeach()
