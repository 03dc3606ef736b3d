# ibvs_batch: sweep files, the batch runner (worker processes, batch/worker.hpp) and summaries.
add_library(ibvs_batch sweep.cpp summary.cpp batch.cpp worker.cpp)
target_link_libraries(ibvs_batch PUBLIC ibvs_sim yaml-cpp nlohmann_json::nlohmann_json CLI11::CLI11)

