# ibvs_regress: the regression gate (`ibvs regress`): golden files, checks, tolerances.
add_library(ibvs_regress regression.cpp)
target_link_libraries(ibvs_regress PUBLIC ibvs_io ibvs_sim ibvs_batch nlohmann_json::nlohmann_json)
