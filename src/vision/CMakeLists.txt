# Blob extraction of thesis §4.3.2 (Algorithms 1–3) plus a synthetic target renderer for tests.
add_library(ibvs_vision blob_extractor.cpp find_rectangle.cpp synthetic_target.cpp)
target_link_libraries(ibvs_vision PUBLIC ibvs_common ${OpenCV_LIBS})
target_include_directories(ibvs_vision SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
