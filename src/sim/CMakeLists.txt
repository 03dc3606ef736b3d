# ibvs_sim: the typed scenario + YAML; the closed loop (the multi-rate scheduler, the one place
# where stages are wired), the command queue, the outer-loop factory; the run driver, its log
# and its metrics.
add_library(ibvs_sim scenario.cpp command_queue.cpp outer_loop_factory.cpp closed_loop.cpp
                     metrics.cpp run_log.cpp run.cpp)
target_link_libraries(ibvs_sim PUBLIC ibvs_common ibvs_plant ibvs_sensing ibvs_control ibvs_vision
                      ibvs_features ibvs_estimation ibvs_disturbance ibvs_target ibvs_camera_effects ibvs_io ibvs_safety ibvs_plugin
                      yaml-cpp nlohmann_json::nlohmann_json)
