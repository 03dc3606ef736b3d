<!--
  Calibration scene for src/calibration (thesis §4.3.1): a free-flying camera over a planar
  checkerboard of exact box geoms (no textures, so every corner position is exact).

  World frame W is MuJoCo's z-up frame (w1 = n1, w2 = −n2, w3 = −n3; see src/common/frames.hpp).

  Checkerboard: 10 × 7 squares of 0.05 m (9 × 6 inner corners), centred on the origin with its
  long side along w1, top face at z = 0. Square (i, j), i = 0..9 along w1 and j = 0..6 along w2,
  is centred at ((i − 4.5)·0.05, (j − 3)·0.05) and is black when i + j is even. The white squares
  are boxes too, tiling the pattern with the black ones in one plane, so no box side sticks out
  of the pattern plane and no square edge is biased by a visible side face. Inner corners are at
  x = (i − 4)·0.05, i = 0..8, and y = (j − 2.5)·0.05, j = 0..5. A white backing board (one square
  of margin, top 1 mm lower) fills any crack between squares; the grey ground is 2 mm lower.

  Lighting as in quadrotor_scene.xml: headlight only, no specular. Names are the interface of
  src/calibration/calibration.cpp: do not rename "rig", "rig_root" or "cam".
-->
<mujoco model="ibvs_calibration">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.001" gravity="0 0 0" density="0" viscosity="0"/>
  <!-- znear / zfar are relative to the extent: 0.01 m and 20 m. -->
  <statistic extent="1" center="0 0 0"/>

  <visual>
    <global offwidth="640" offheight="480"/>
    <!-- Tessellation: every visible geom is flat under the directional headlight, so its shade
         is constant over a face and only the outline matters: 64 slices per circle (a 64-gon,
         radius error 0.12 %), and the fewest stacks / quads MuJoCo can draw (a disc top is a
         64-triangle fan instead of 1024 triangles, a box face one quad instead of 16). The
         default 32 stacks and 4 quads cost 0.6 ms of every 700x700 frame for no visible change. -->
    <quality shadowsize="0" offsamples="0" numslices="64" numstacks="2" numquads="1"/>
    <map znear="0.01" zfar="20"/>
    <headlight ambient="0.45 0.45 0.45" diffuse="0.55 0.55 0.55" specular="0 0 0"/>
  </visual>

  <asset>
    <material name="ground" rgba="0.45 0.45 0.45 1" specular="0" shininess="0" reflectance="0"/>
    <material name="white" rgba="1 1 1 1" specular="0" shininess="0" reflectance="0"/>
    <material name="black" rgba="0 0 0 1" specular="0" shininess="0" reflectance="0"/>
  </asset>

  <default>
    <default class="square">
      <geom type="box" size="0.025 0.025 0.0005" contype="0" conaffinity="0"/>
    </default>
  </default>

  <worldbody>
    <geom name="ground" type="plane" size="20 20 5" pos="0 0 -0.002" material="ground"
          contype="0" conaffinity="0"/>
    <geom name="backing" type="box" size="0.3 0.225 0.0005" pos="0 0 -0.0015" material="white"
          contype="0" conaffinity="0"/>
    <body name="checkerboard" childclass="square">
      <geom name="sq0_0" pos="-0.225 -0.150 -0.0005" material="black"/>
      <geom name="sq1_0" pos="-0.175 -0.150 -0.0005" material="white"/>
      <geom name="sq2_0" pos="-0.125 -0.150 -0.0005" material="black"/>
      <geom name="sq3_0" pos="-0.075 -0.150 -0.0005" material="white"/>
      <geom name="sq4_0" pos="-0.025 -0.150 -0.0005" material="black"/>
      <geom name="sq5_0" pos="0.025 -0.150 -0.0005" material="white"/>
      <geom name="sq6_0" pos="0.075 -0.150 -0.0005" material="black"/>
      <geom name="sq7_0" pos="0.125 -0.150 -0.0005" material="white"/>
      <geom name="sq8_0" pos="0.175 -0.150 -0.0005" material="black"/>
      <geom name="sq9_0" pos="0.225 -0.150 -0.0005" material="white"/>
      <geom name="sq0_1" pos="-0.225 -0.100 -0.0005" material="white"/>
      <geom name="sq1_1" pos="-0.175 -0.100 -0.0005" material="black"/>
      <geom name="sq2_1" pos="-0.125 -0.100 -0.0005" material="white"/>
      <geom name="sq3_1" pos="-0.075 -0.100 -0.0005" material="black"/>
      <geom name="sq4_1" pos="-0.025 -0.100 -0.0005" material="white"/>
      <geom name="sq5_1" pos="0.025 -0.100 -0.0005" material="black"/>
      <geom name="sq6_1" pos="0.075 -0.100 -0.0005" material="white"/>
      <geom name="sq7_1" pos="0.125 -0.100 -0.0005" material="black"/>
      <geom name="sq8_1" pos="0.175 -0.100 -0.0005" material="white"/>
      <geom name="sq9_1" pos="0.225 -0.100 -0.0005" material="black"/>
      <geom name="sq0_2" pos="-0.225 -0.050 -0.0005" material="black"/>
      <geom name="sq1_2" pos="-0.175 -0.050 -0.0005" material="white"/>
      <geom name="sq2_2" pos="-0.125 -0.050 -0.0005" material="black"/>
      <geom name="sq3_2" pos="-0.075 -0.050 -0.0005" material="white"/>
      <geom name="sq4_2" pos="-0.025 -0.050 -0.0005" material="black"/>
      <geom name="sq5_2" pos="0.025 -0.050 -0.0005" material="white"/>
      <geom name="sq6_2" pos="0.075 -0.050 -0.0005" material="black"/>
      <geom name="sq7_2" pos="0.125 -0.050 -0.0005" material="white"/>
      <geom name="sq8_2" pos="0.175 -0.050 -0.0005" material="black"/>
      <geom name="sq9_2" pos="0.225 -0.050 -0.0005" material="white"/>
      <geom name="sq0_3" pos="-0.225 0.000 -0.0005" material="white"/>
      <geom name="sq1_3" pos="-0.175 0.000 -0.0005" material="black"/>
      <geom name="sq2_3" pos="-0.125 0.000 -0.0005" material="white"/>
      <geom name="sq3_3" pos="-0.075 0.000 -0.0005" material="black"/>
      <geom name="sq4_3" pos="-0.025 0.000 -0.0005" material="white"/>
      <geom name="sq5_3" pos="0.025 0.000 -0.0005" material="black"/>
      <geom name="sq6_3" pos="0.075 0.000 -0.0005" material="white"/>
      <geom name="sq7_3" pos="0.125 0.000 -0.0005" material="black"/>
      <geom name="sq8_3" pos="0.175 0.000 -0.0005" material="white"/>
      <geom name="sq9_3" pos="0.225 0.000 -0.0005" material="black"/>
      <geom name="sq0_4" pos="-0.225 0.050 -0.0005" material="black"/>
      <geom name="sq1_4" pos="-0.175 0.050 -0.0005" material="white"/>
      <geom name="sq2_4" pos="-0.125 0.050 -0.0005" material="black"/>
      <geom name="sq3_4" pos="-0.075 0.050 -0.0005" material="white"/>
      <geom name="sq4_4" pos="-0.025 0.050 -0.0005" material="black"/>
      <geom name="sq5_4" pos="0.025 0.050 -0.0005" material="white"/>
      <geom name="sq6_4" pos="0.075 0.050 -0.0005" material="black"/>
      <geom name="sq7_4" pos="0.125 0.050 -0.0005" material="white"/>
      <geom name="sq8_4" pos="0.175 0.050 -0.0005" material="black"/>
      <geom name="sq9_4" pos="0.225 0.050 -0.0005" material="white"/>
      <geom name="sq0_5" pos="-0.225 0.100 -0.0005" material="white"/>
      <geom name="sq1_5" pos="-0.175 0.100 -0.0005" material="black"/>
      <geom name="sq2_5" pos="-0.125 0.100 -0.0005" material="white"/>
      <geom name="sq3_5" pos="-0.075 0.100 -0.0005" material="black"/>
      <geom name="sq4_5" pos="-0.025 0.100 -0.0005" material="white"/>
      <geom name="sq5_5" pos="0.025 0.100 -0.0005" material="black"/>
      <geom name="sq6_5" pos="0.075 0.100 -0.0005" material="white"/>
      <geom name="sq7_5" pos="0.125 0.100 -0.0005" material="black"/>
      <geom name="sq8_5" pos="0.175 0.100 -0.0005" material="white"/>
      <geom name="sq9_5" pos="0.225 0.100 -0.0005" material="black"/>
      <geom name="sq0_6" pos="-0.225 0.150 -0.0005" material="black"/>
      <geom name="sq1_6" pos="-0.175 0.150 -0.0005" material="white"/>
      <geom name="sq2_6" pos="-0.125 0.150 -0.0005" material="black"/>
      <geom name="sq3_6" pos="-0.075 0.150 -0.0005" material="white"/>
      <geom name="sq4_6" pos="-0.025 0.150 -0.0005" material="black"/>
      <geom name="sq5_6" pos="0.025 0.150 -0.0005" material="white"/>
      <geom name="sq6_6" pos="0.075 0.150 -0.0005" material="black"/>
      <geom name="sq7_6" pos="0.125 0.150 -0.0005" material="white"/>
      <geom name="sq8_6" pos="0.175 0.150 -0.0005" material="black"/>
      <geom name="sq9_6" pos="0.225 0.150 -0.0005" material="white"/>
    </body>

    <!-- Camera rig: the identity camera orientation in an FLU body gives c1 = forward, c2 = right,
         c3 = down (C = B), as the "down" camera of quadrotor_scene.xml. The renderer sets fovy. -->
    <body name="rig" pos="0 0 1">
      <freejoint name="rig_root"/>
      <inertial pos="0 0 0" mass="0.1" diaginertia="1e-4 1e-4 1e-4"/>
      <camera name="cam" pos="0 0 0" fovy="69.98"/>
    </body>
  </worldbody>
</mujoco>
