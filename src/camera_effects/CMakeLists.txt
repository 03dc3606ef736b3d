# ibvs_camera_effects: camera realism on rendered CV_8UC1 images and their timestamps — read and
# shot noise, exposure (gain/offset over time), motion blur by sub-frame averaging, frame latency
# and dropped frames. Pure image/signal operations: nothing of MuJoCo, YAML or logging.
add_library(ibvs_camera_effects camera_effects.cpp frame_delay_line.cpp pixel_noise.cpp)
target_link_libraries(ibvs_camera_effects PUBLIC ibvs_common ${IBVS_OPENCV_LIBS})
target_include_directories(ibvs_camera_effects SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
# The noise kernels: no errno branch in std::sqrt (lets the loops vectorise) and no fused
# multiply-add, so vector and scalar code round alike on every target (pixel_noise.hpp).
set_source_files_properties(pixel_noise.cpp PROPERTIES COMPILE_OPTIONS
                            "-fno-math-errno;-ffp-contract=off")
