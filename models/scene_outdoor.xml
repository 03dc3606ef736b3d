<!--
  Scene preset `outdoor` (scene.preset: outdoor; issue 19): the plain scene of
  quadrotor_scene.xml (included) outdoors: a grass-like floor (MuJoCo's procedural flat texture
  with random dark and light marks), a sun (a directional light 60 deg above the horizon that
  casts shadows, the airframe's included), sky-bright ambient, and the four disc-sized
  distractors of the lab preset (dark stones here). Procedural textures only.
-->
<mujoco model="ibvs_quadrotor_outdoor">
  <include file="quadrotor_scene.xml"/>
  <visual>
    <quality shadowsize="1024"/>
    <map shadowclip="0.3" znear="0.005" zfar="50"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.1 0.1 0.1" specular="0 0 0"/>
  </visual>
  <asset>
    <!-- 64 texels over 0.5 m of floor (2 size / texrepeat): 7.8-mm texels, no smaller than a
         pixel's footprint (see scene_lab.xml) -->
    <texture name="grass" type="2d" builtin="flat" rgb1="0.36 0.42 0.28" mark="random"
             markrgb="0.22 0.28 0.16" random="0.25" width="64" height="64"/>
    <material name="outdoor_floor" texture="grass" texrepeat="200 200" specular="0" shininess="0"
              reflectance="0"/>
    <material name="distractor" rgba="0.08 0.07 0.06 1" specular="0" shininess="0"/>
  </asset>
  <worldbody>
    <geom name="floor_visual" type="plane" size="50 50 5" pos="0 0 -0.0015"
          material="outdoor_floor" contype="0" conaffinity="0"/>
    <!-- The sun: 60 deg above the horizon (W: x north, y west) -->
    <light name="sun" directional="true" castshadow="true" pos="0 0 10" dir="0.43 -0.25 -0.87"
           diffuse="0.6 0.6 0.58" specular="0.1 0.1 0.1"/>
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
