<!--
  Simulated quadrotor of thesis §3.8.1 over the planar ground target.

  World frame W is MuJoCo's z-up frame: w1 = north (n1), w2 = west (−n2), w3 = up (−n3); the
  conversion to the NED frame N lives only in src/common/frames.*. Bodies use FLU axes
  (forward-left-up); the body frame B of the thesis is FRD.

  Values below are defaults: the plant overrides mass, inertia, rotor geometry, thrust limits,
  reaction-torque ratio, camera offset and fovy, and the board / disc sizes from the scenario
  (src/plant/plant.cpp, src/sensing/renderer.cpp). Names are the interface: do not rename.
-->
<mujoco model="ibvs_quadrotor">
  <compiler angle="radian" autolimits="true"/>
  <!-- Thesis g = 9.8 m/s² (§3.8.1). 1 ms physics step, semi-implicit Euler (2.6 µs per step;
       RK4 costs 15 µs; the plant tests pass with either). The inner loop runs at 3 ms. -->
  <option timestep="0.001" gravity="0 0 -9.8" integrator="Euler" density="0" viscosity="0"/>
  <statistic extent="2" center="0 0 1"/>

  <visual>
    <!-- Off-screen buffer matches the rendered image; the renderer sets it per scenario. -->
    <global offwidth="640" offheight="480"/>
    <!-- Tessellation: every visible geom is flat under the directional headlight, so its shade
         is constant over a face and only the outline matters: 64 slices per circle (a 64-gon,
         radius error 0.12 %), and the fewest stacks / quads MuJoCo can draw (a disc top is a
         64-triangle fan instead of 1024 triangles, a box face one quad instead of 16). The
         default 32 stacks and 4 quads cost 0.6 ms of every 700x700 frame for no visible change. -->
    <quality shadowsize="0" offsamples="0" numslices="64" numstacks="2" numquads="1"/>
    <map znear="0.005" zfar="50"/>
    <headlight ambient="0.45 0.45 0.45" diffuse="0.55 0.55 0.55" specular="0 0 0"/>
  </visual>

  <asset>
    <material name="ground" rgba="0.45 0.45 0.45 1" specular="0" shininess="0" reflectance="0"/>
    <material name="board" rgba="1 1 1 1" specular="0" shininess="0" reflectance="0"/>
    <material name="disc" rgba="0 0 0 1" specular="0" shininess="0" reflectance="0"/>
    <material name="vehicle" rgba="0.2 0.2 0.8 1"/>
  </asset>

  <worldbody>
    <!-- Level ground, 2 mm below the target plane so the board and discs sit at z_N = 0. -->
    <geom name="ground" type="plane" size="50 50 5" pos="0 0 -0.002" material="ground"/>

    <!-- Target: white board, long axis along n1, four black discs at (±0.25, ±0.2, 0) m in N.
         Disc tops are at z = 0; the board top is 0.5 mm lower to avoid depth fighting. -->
    <body name="target" pos="0 0 0">
      <geom name="board" type="box" size="0.4 0.3 0.00075" pos="0 0 -0.00125" material="board"/>
      <geom name="disc1" type="cylinder" size="0.05 0.0005" pos="0.25 -0.2 -0.0005" material="disc"
            contype="0" conaffinity="0"/>
      <geom name="disc2" type="cylinder" size="0.05 0.0005" pos="-0.25 -0.2 -0.0005" material="disc"
            contype="0" conaffinity="0"/>
      <geom name="disc3" type="cylinder" size="0.05 0.0005" pos="-0.25 0.2 -0.0005" material="disc"
            contype="0" conaffinity="0"/>
      <geom name="disc4" type="cylinder" size="0.05 0.0005" pos="0.25 0.2 -0.0005" material="disc"
            contype="0" conaffinity="0"/>
    </body>

    <!-- Quadrotor: COG at the body origin; explicit inertia (§3.8.1), massless visual geoms in
         group 3 so the downward camera does not see the airframe. -->
    <body name="quadrotor" pos="-1 0.6 3">
      <freejoint name="root"/>
      <inertial pos="0 0 0" mass="1.2" diaginertia="0.013 0.013 0.023"/>
      <geom name="hull" type="box" size="0.06 0.06 0.02" mass="0" group="3" material="vehicle"/>
      <geom name="arm13" type="capsule" fromto="0.159 -0.159 0 -0.159 0.159 0" size="0.01" mass="0"
            group="3" material="vehicle"/>
      <geom name="arm24" type="capsule" fromto="-0.159 -0.159 0 0.159 0.159 0" size="0.01" mass="0"
            group="3" material="vehicle"/>
      <!-- Rotor sites in FLU: 1 front-right, 2 rear-right, 3 rear-left, 4 front-left ((2.12)). -->
      <site name="rotor1" pos="0.159 -0.159 0.02"/>
      <site name="rotor2" pos="-0.159 -0.159 0.02"/>
      <site name="rotor3" pos="-0.159 0.159 0.02"/>
      <site name="rotor4" pos="0.159 0.159 0.02"/>
      <!-- Downward camera: a MuJoCo camera looks along its −z with +x to the image right, so the
           identity orientation in an FLU body gives c1 = forward, c2 = right, c3 = down (B = C). -->
      <camera name="down" pos="0 0 0" fovy="69.98"/>
    </body>
  </worldbody>

  <!-- Rotor i: thrust f_i = ctrl along +z_FLU (−b3) at the rotor site, and reaction torque
       k·f_i about the rotor axis with the signs of (2.12): τ3 = k (f2 + f4 − f1 − f3) about b3
       (= −z_FLU). gear = (force_xyz, torque_xyz) in the site frame; the plant sets k and the
       thrust range. -->
  <actuator>
    <motor name="rotor1" site="rotor1" gear="0 0 1 0 0 0.016" ctrlrange="0 5.88"/>
    <motor name="rotor2" site="rotor2" gear="0 0 1 0 0 -0.016" ctrlrange="0 5.88"/>
    <motor name="rotor3" site="rotor3" gear="0 0 1 0 0 0.016" ctrlrange="0 5.88"/>
    <motor name="rotor4" site="rotor4" gear="0 0 1 0 0 -0.016" ctrlrange="0 5.88"/>
  </actuator>
</mujoco>
