# The `ibvs` command-line tool, built at build/ibvs (DESIGN.md §4).
add_executable(ibvs ibvs_main.cpp)
target_link_libraries(ibvs PRIVATE ibvs_io ibvs_regress ibvs_sim ibvs_calibration ibvs_batch CLI11::CLI11)
set_target_properties(ibvs PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
