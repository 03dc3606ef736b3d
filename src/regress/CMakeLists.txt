# ibvs_regress: the regression gate (golden metrics of scenario runs and sweeps).
add_library(ibvs_regress regression.cpp)
target_link_libraries(ibvs_regress PUBLIC ibvs_sim ibvs_batch nlohmann_json::nlohmann_json)
