# Image-space parameters mean the same at any resolution with the same field of view: scenarios
# keep their outcome at a lower resolution (scripts/resolution_study.py). The 2800-px thesis
# scenarios are compared at 350 px against 700 px (the resolution their goldens check, so the
# reference outcome is itself gated); the 700-px recovery scenarios at 350 px against their own.
# The whole table (every scenario at 1/2, 1/4 and 2x of its camera) is produced by hand with the
# same script (scenarios/README.md, "Image lengths").
set(S ${CMAKE_SOURCE_DIR}/scenarios)
add_test(NAME resolution_thesis_350px
         COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/scripts/resolution_study.py
                 --ibvs $<TARGET_FILE:ibvs> --reference 0.25 --scales 0.125
                 --out ${CMAKE_CURRENT_BINARY_DIR}/work/thesis
                 ${S}/thesis/nmpc_visibility.yaml ${S}/thesis/nmpc_visibility_edge.yaml
                 ${S}/thesis/nmpc_adaptive.yaml ${S}/thesis/empc.yaml)
add_test(NAME resolution_recovery_350px
         COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/scripts/resolution_study.py
                 --ibvs $<TARGET_FILE:ibvs> --scales 0.5
                 --out ${CMAKE_CURRENT_BINARY_DIR}/work/recovery
                 ${S}/recovery/nmpc_adaptive_edge_start.yaml ${S}/recovery/nmpc_blackout.yaml)
set_tests_properties(resolution_thesis_350px resolution_recovery_350px PROPERTIES LABELS integration)
