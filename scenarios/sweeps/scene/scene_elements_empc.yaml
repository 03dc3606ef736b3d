# Scene and camera realism (issue 19): the thesis EMPC set-up (thesis/empc.yaml) at 700 x 700 px (the
# 2800-px field of view) from the thesis start, in each scene preset and with each of its
# elements on its own: extraction success (frames lost), wrong point sets reported as found
# (frames_wrong_points against log.csv tp1..tp4), the feature error against the ideal features
# of each frame's pose, outcome, settle time, and the render time per frame (timing.csv /
# metrics.json wall_time_breakdown_s.render over 667 frames). scenarios/sweeps/scene/README.md.
#   build/ibvs batch scenarios/sweeps/scene/scene_elements_empc.yaml --out OUT --jobs 2
name: scene_elements_empc
base: ../../thesis/empc.yaml
set:
  camera: {width: 700, height: 700, pixel_size_m: 5.6e-6}
cases:
  scene:
    - {name: plain}
    - {name: plain_shadows, set: {camera.shadows: true}}
    - {name: lab, set: {scene.preset: lab}}
    - {name: lab_shadows, set: {scene.preset: lab, camera.shadows: true}}
    - {name: lab_shadow_map, set: {scene.preset: lab, camera.shadows: true, camera.shadow_method: shadow_map}}
    - {name: lab_distractors_0.3m, set: {scene.preset: lab, scene.distractors: 4, scene.distractor_distance_m: 0.3}}
    - {name: lab_distractors_0.1m, set: {scene.preset: lab, scene.distractors: 4, scene.distractor_distance_m: 0.1}}
    - {name: lab_distractor_on_board, set: {scene.preset: lab, scene.distractors: 1, scene.distractor_distance_m: -0.15}}
    - {name: lab_distractors_on_board, set: {scene.preset: lab, scene.distractors: 4, scene.distractor_distance_m: -0.15}}
    - {name: lab_glossy, set: {scene.preset: lab, scene.glossy_board: true}}
    - {name: lab_light_change, set: {scene.preset: lab, camera.shadows: true, scene.light.change_amplitude: 0.6, scene.light.change_period_s: 3}}
    - {name: lab_all_0.3m, set: {scene.preset: lab, camera.shadows: true, scene.distractors: 4, scene.distractor_distance_m: 0.3, scene.glossy_board: true}}
    - {name: outdoor_shadows, set: {scene.preset: outdoor, camera.shadows: true}}
    - {name: outdoor_low_sun, set: {scene.preset: outdoor, camera.shadows: true, scene.sun.elevation_deg: 25, scene.sun.azimuth_deg: 120}}
    - {name: outdoor_all_0.3m, set: {scene.preset: outdoor, camera.shadows: true, scene.distractors: 4, scene.distractor_distance_m: 0.3}}
    - {name: lab_occluder, set: {scene.preset: lab, scene.occluder.enabled: true, scene.occluder.pass_s: 8}}
