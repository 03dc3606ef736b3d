# ibvs_io: writing run outputs (files only): the atomic output folder, CSV rows with fixed
# formatting, PNG frames and video.
add_library(ibvs_io output_dir.cpp csv_row.cpp frame_sink.cpp)
target_link_libraries(ibvs_io PUBLIC ${OpenCV_LIBS})
target_include_directories(ibvs_io SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
