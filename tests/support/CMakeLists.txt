# ibvs_test_support: test-only helpers in namespace ibvs::test (synthetic target images and
# dots, sample poses, Welch PSD estimates); included as "support/<file>.hpp".
add_library(ibvs_test_support synthetic_target.cpp)
target_link_libraries(ibvs_test_support PUBLIC ibvs_vision)
target_include_directories(ibvs_test_support PUBLIC ${CMAKE_SOURCE_DIR}/tests)
