# ibvs_disturbance: wind models (constant, 1-cosine gusts, Dryden) and airframe drag.
add_library(ibvs_disturbance gaussian.cpp gust.cpp dryden.cpp wind.cpp drag.cpp)
target_link_libraries(ibvs_disturbance PUBLIC ibvs_common)
