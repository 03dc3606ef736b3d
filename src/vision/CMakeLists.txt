# Blob extraction of thesis §4.3.2 (Algorithms 1–3); the synthetic target renderer of the tests
# is in tests/support.
add_library(ibvs_vision blob_extractor.cpp find_rectangle.cpp)
target_link_libraries(ibvs_vision PUBLIC ibvs_common ${IBVS_OPENCV_LIBS})
target_include_directories(ibvs_vision SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
