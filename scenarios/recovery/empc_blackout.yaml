# A 2-s camera blackout (black frames) during the descent of the thesis EMPC at 700 x 700 px:
# hold, brake with the onboard velocity sensor, climb; the observer stops predicting after
# observer.gap_reset_s and restarts from the velocity sensor when the frames return.
name: recovery_empc_blackout
duration_s: 20
seed: 1
camera: {width: 700, height: 700, focal_length_m: 2.8e-3, pixel_size_m: 5.6e-6}
controller: {type: empc}
faults:
  camera: {mode: black, start_s: 1.5, duration_s: 2}
