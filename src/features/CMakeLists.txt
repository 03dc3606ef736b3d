# ibvs_features: metric sensor points, virtual image plane (2.20)–(2.21), image moments (2.27),
# their kinematics (2.28) and the camera-offset compensation of §4.3.3. Pure math.
add_library(ibvs_features feature_params.cpp virtual_plane.cpp image_moments.cpp
                          feature_pipeline.cpp)
target_link_libraries(ibvs_features PUBLIC ibvs_common)
