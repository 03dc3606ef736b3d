ibvs_add_test(test_features SOURCES test_image_moments.cpp test_virtual_plane.cpp
              test_feature_pipeline.cpp LIBS ibvs_features ibvs_test_support LABELS unit)
