# ibvs_io: run outputs (log.csv, metrics.json, scenario.yaml, frames/) written atomically.
add_library(ibvs_io output_dir.cpp run_log.cpp)
target_link_libraries(ibvs_io PUBLIC ibvs_sim nlohmann_json::nlohmann_json ${OpenCV_LIBS})
