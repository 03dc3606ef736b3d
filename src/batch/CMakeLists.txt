# ibvs_batch: sweep files, the batch runner (one `ibvs run` process per run) and summaries.
add_library(ibvs_batch sweep.cpp summary.cpp batch.cpp)
target_link_libraries(ibvs_batch PUBLIC ibvs_sim yaml-cpp nlohmann_json::nlohmann_json CLI11::CLI11)

# Stand-alone front end of `batch` and `merge` (same flags as build/ibvs), for the tests.
add_executable(ibvs_batch_driver batch_driver.cpp)
target_link_libraries(ibvs_batch_driver PRIVATE ibvs_batch)
set_target_properties(ibvs_batch_driver PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
