ibvs_add_test(test_camera SOURCES test_camera.cpp LIBS ibvs_sensing ibvs_plant LABELS integration)
ibvs_add_test(test_renderer_reuse SOURCES test_renderer_reuse.cpp LIBS ibvs_sensing ibvs_plant LABELS integration)
ibvs_add_test(test_scene_presets SOURCES test_scene_presets.cpp LIBS ibvs_sim LABELS integration)
