# The Python module (src/python) under pytest (Debian's python3-pytest), one ctest test per
# pytest test file; IBVS_IBVS is the CLI the tests compare against.
foreach(file test_module.py)
  get_filename_component(name ${file} NAME_WE)
  add_test(NAME python_${name}
           COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/${file})
  set_tests_properties(python_${name} PROPERTIES LABELS integration
                       ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python:${CMAKE_SOURCE_DIR}/scripts/examples;IBVS_IBVS=$<TARGET_FILE:ibvs>;IBVS_WORK=${CMAKE_CURRENT_BINARY_DIR}/work")
endforeach()
