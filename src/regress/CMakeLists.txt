# ibvs_regress: the regression gate (`ibvs regress`): golden files, named tolerances, checks.
add_library(ibvs_regress check.cpp regression.cpp)
target_link_libraries(ibvs_regress PUBLIC ibvs_sim ibvs_batch nlohmann_json::nlohmann_json)
