# The documentation is kept true by tests (tests/README.md, "integration/docs").

# Every relative link and repository path written in a Markdown file exists; no Markdown file
# refers to ../shared or carries "issue N" / "in progress" / "not built yet" notes.
add_test(NAME docs_paths_exist
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_docs_paths.py ${CMAKE_SOURCE_DIR})
set_tests_properties(docs_paths_exist PROPERTIES LABELS integration)

# Every log.csv column and metrics.json key a run writes is in src/README.md's tables.
add_test(NAME docs_outputs_documented
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_outputs_documented.py
                 $<TARGET_FILE:ibvs> ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/work/outputs)
set_tests_properties(docs_outputs_documented PROPERTIES LABELS integration)

# The README's ten-minute tour runs (at 240 x 240 px, 2 s) and writes its outputs. It needs the
# CLI and the Python module (target ibvs_python in src/python).
add_test(NAME docs_readme_tour
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_readme_tour.py
                 ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/work)
set_tests_properties(docs_readme_tour PROPERTIES LABELS integration TIMEOUT 900)
