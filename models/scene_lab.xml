<!--
  Scene preset `lab` (scene.preset: lab; issue 19): the plain scene of quadrotor_scene.xml
  (included: the same vehicle, board, discs and ground) in a lab: a tiled floor, two ceiling
  spotlights, the one almost above the board casting shadows (the vehicle's airframe casts its
  own across the board as it nears it: the renderer draws group 3 for the presets), a dimmer
  headlight, and four dark disc-sized distractors that the plant
  places at scene.distractor_distance_m from the board's edges (scene.distractors of them; the
  others stay hidden below the floor). Every texture is MuJoCo's procedural (builtin) kind:
  nothing is downloaded or stored as an image.
-->
<mujoco model="ibvs_quadrotor_lab">
  <include file="quadrotor_scene.xml"/>
  <visual>
    <!-- Shadow map of the main light: 512² over the central 36° of its cone (shadowscale 0.3, a
         2.3-m square of floor around the board; no shadows fall outside it): 4.4-mm texels, no
         acne on the 1.5-mm board (512² over the default 72°: acne; 1024²: +0.3 ms a frame) -->
    <quality shadowsize="512"/>
    <map shadowclip="0.3" shadowscale="0.3" znear="0.005" zfar="50"/>
    <headlight ambient="0.3 0.3 0.3" diffuse="0.25 0.25 0.25" specular="0 0 0"/>
  </visual>
  <asset>
    <!-- Floor tiles: the texture spans 1 m of floor (2 size / texrepeat), a checker of four 0.5-m
         tiles in two greys with 8-mm darker grout along its edges. 128 texels: a texel (7.8 mm)
         is no smaller than a pixel's footprint at the 700-px thesis field of view up to 3.5 m
         (2 mm per metre of depth), so the point-sampled texture does not alias
         (RenderOptions::smooth_textures; tests/integration/camera checks the rule) -->
    <texture name="lab_tiles" type="2d" builtin="checker" rgb1="0.55 0.55 0.53"
             rgb2="0.47 0.47 0.45" mark="edge" markrgb="0.33 0.33 0.32" width="128" height="128"/>
    <material name="lab_floor" texture="lab_tiles" texrepeat="100 100" specular="0" shininess="0"
              reflectance="0"/>
    <material name="distractor" rgba="0.05 0.05 0.05 1" specular="0" shininess="0"/>
  </asset>
  <worldbody>
    <!-- Visual floor 0.5 mm above the collision ground (which stays the contact surface) -->
    <geom name="floor_visual" type="plane" size="50 50 5" pos="0 0 -0.0015" material="lab_floor"
          contype="0" conaffinity="0"/>
    <light name="ceiling1" pos="0.6 0.4 3.5" dir="-0.17 -0.11 -1" directional="false"
           castshadow="true" cutoff="60" exponent="2" diffuse="0.45 0.45 0.45"
           specular="0.4 0.4 0.4" attenuation="1 0 0"/>
    <light name="ceiling2" pos="-1.5 -1.0 3.5" dir="0.3 0.2 -1" directional="false"
           castshadow="false" cutoff="60" exponent="2" diffuse="0.3 0.3 0.3"
           specular="0.05 0.05 0.05" attenuation="1 0 0"/>
    <!-- Distractors: the plant sets their positions (hidden below the floor until then) -->
    <geom name="distractor1" type="cylinder" size="0.05 0.0005" pos="0 0 -1" material="distractor" contype="0" conaffinity="0"/>
    <geom name="distractor2" type="cylinder" size="0.05 0.0005" pos="0 0 -1" material="distractor" contype="0" conaffinity="0"/>
    <geom name="distractor3" type="cylinder" size="0.05 0.0005" pos="0 0 -1" material="distractor" contype="0" conaffinity="0"/>
    <geom name="distractor4" type="cylinder" size="0.05 0.0005" pos="0 0 -1" material="distractor" contype="0" conaffinity="0"/>
    <!-- Occluder: a dark 0.8-m bar 6 cm wide that the loop moves across the view
         (scene.occluder.*; parked out of sight until then) -->
    <body name="occluder" pos="0 0 -5">
      <geom name="occluder" type="box" size="0.4 0.03 0.01" material="distractor" contype="0"
            conaffinity="0"/>
    </body>
  </worldbody>
</mujoco>
