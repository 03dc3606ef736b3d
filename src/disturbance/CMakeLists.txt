# ibvs_disturbance: wind models (constant, 1-cosine gusts, Dryden), airframe drag, and the two
# as one stage per physics step (air.hpp).
add_library(ibvs_disturbance gaussian.cpp gust.cpp dryden.cpp wind.cpp drag.cpp air.cpp)
target_link_libraries(ibvs_disturbance PUBLIC ibvs_common)
