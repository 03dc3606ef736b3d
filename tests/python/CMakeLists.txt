# The Python package (src/python) under pytest (Debian's python3-pytest), one ctest test per
# pytest test file; IBVS_IBVS is the CLI the tests compare against, IBVS_BUILD_DIR the build
# test_install.py's `pip install` reuses. 240 x 240 px and short episodes (about 2 min in all).
foreach(file test_module.py test_contract.py test_vector_env.py test_install.py test_docs.py
             test_learned_policy.py)
  get_filename_component(name ${file} NAME_WE)
  add_test(NAME python_${name}
           COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/${file})
  set_tests_properties(python_${name} PROPERTIES LABELS integration TIMEOUT 600
                       ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python:${CMAKE_SOURCE_DIR}/scripts/examples;IBVS_IBVS=$<TARGET_FILE:ibvs>;IBVS_WORK=${CMAKE_CURRENT_BINARY_DIR}/work;IBVS_BUILD_DIR=${CMAKE_BINARY_DIR}")
endforeach()
