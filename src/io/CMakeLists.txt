# ibvs_io: writing run outputs (files only): the atomic output folder and its lock, CSV rows
# with fixed formatting, PNG frames and video — the last two through the media module below,
# which the library loads on first use (media.hpp) so that processes writing no images never
# load OpenCV's codec libraries.
add_library(ibvs_io output_dir.cpp folder_lock.cpp csv_row.cpp frame_sink.cpp media.cpp)
target_link_libraries(ibvs_io PUBLIC ${IBVS_OPENCV_LIBS} PRIVATE ${CMAKE_DL_LIBS})
target_include_directories(ibvs_io SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

# libibvs_media.so, beside build/ibvs (the loader also looks next to the running executable).
add_library(ibvs_media MODULE media_module.cpp)
target_link_libraries(ibvs_media PRIVATE ${IBVS_OPENCV_MEDIA_LIBS})
target_include_directories(ibvs_media SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
set_target_properties(ibvs_media PROPERTIES OUTPUT_NAME ibvs_media PREFIX lib
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR} CXX_VISIBILITY_PRESET hidden)
target_compile_definitions(ibvs_io PRIVATE
                           IBVS_MEDIA_MODULE_BUILD_PATH="$<TARGET_FILE:ibvs_media>")
# Whatever links ibvs_io gets the module built with it.
add_dependencies(ibvs_io ibvs_media)
