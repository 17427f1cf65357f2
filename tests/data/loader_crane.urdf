<?xml version="1.0"?>
<!--
  The example loader crane (src/hydrotraj/examples/loader_crane/machine.yaml), written by hand
  from its modified-DH table: T(i-1,i) = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i).
  Rz(q) and Tz(d) commute, so each joint origin is Rx(alpha) Tx(a) Tz(d):
  xyz = (a, -d sin(alpha), d cos(alpha)), rpy = (alpha, 0, 0), axis z.
  Each link frame is the DH frame; inertials sit at the com with the box inertia
  (m/12) diag(b^2 + c^2, a^2 + c^2, a^2 + b^2).
  The pantograph (level = -(boom + jib)) has two masters, which a URDF <mimic> cannot say,
  so this file is the open chain; level and rotator have no limits (continuous).
-->
<robot name="loader_crane">
  <link name="base"/>

  <link name="column">
    <inertial>
      <origin xyz="0.1 0 -1.0" rpy="0 0 0"/>
      <mass value="350"/>
      <!-- box 0.5 x 0.5 x 2.0 m -->
      <inertia ixx="123.95833333333334" ixy="0" ixz="0" iyy="123.95833333333334" iyz="0"
               izz="14.583333333333334"/>
    </inertial>
  </link>
  <joint name="slew" type="revolute">
    <parent link="base"/>
    <child link="column"/>
    <origin xyz="0 0 2.0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="1e6" velocity="10"/>
  </joint>

  <link name="boom">
    <inertial>
      <origin xyz="1.75 0.1 0" rpy="0 0 0"/>
      <mass value="400"/>
      <!-- box 3.5 x 0.35 x 0.3 m -->
      <inertia ixx="7.083333333333333" ixy="0" ixz="0" iyy="411.33333333333337" iyz="0"
               izz="412.4166666666667"/>
    </inertial>
  </link>
  <joint name="boom" type="revolute">
    <parent link="column"/>
    <child link="boom"/>
    <origin xyz="0.3 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <!-- -10 deg .. 85 deg -->
    <limit lower="-0.17453292519943295" upper="1.4835298641951802" effort="1e6" velocity="10"/>
  </joint>

  <link name="jib">
    <inertial>
      <origin xyz="1.5 0 0" rpy="0 0 0"/>
      <mass value="250"/>
      <!-- box 3.0 x 0.3 x 0.25 m -->
      <inertia ixx="3.177083333333333" ixy="0" ixz="0" iyy="188.80208333333331" iyz="0"
               izz="189.375"/>
    </inertial>
  </link>
  <joint name="jib" type="revolute">
    <parent link="boom"/>
    <child link="jib"/>
    <origin xyz="3.5 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <!-- -165 deg .. 0 deg -->
    <limit lower="-2.8797932657906435" upper="0" effort="1e6" velocity="10"/>
  </joint>

  <link name="level_link">
    <inertial>
      <origin xyz="0 -0.3 0" rpy="0 0 0"/>
      <mass value="60"/>
      <!-- box 0.15 x 0.6 x 0.15 m -->
      <inertia ixx="1.9125" ixy="0" ixz="0" iyy="0.225" iyz="0" izz="1.9125"/>
    </inertial>
  </link>
  <joint name="level" type="continuous">
    <parent link="jib"/>
    <child link="level_link"/>
    <origin xyz="3.0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>

  <link name="rotator">
    <inertial>
      <origin xyz="0 0 0.3" rpy="0 0 0"/>
      <mass value="100"/>
      <!-- box 0.3 x 0.3 x 0.6 m -->
      <inertia ixx="3.75" ixy="0" ixz="0" iyy="3.75" iyz="0" izz="1.5"/>
    </inertial>
  </link>
  <joint name="rotator" type="continuous">
    <parent link="level_link"/>
    <child link="rotator"/>
    <!-- alpha = 90 deg, d = 0.6 m: xyz = (0, -0.6 sin 90, 0.6 cos 90) -->
    <origin xyz="0 -0.6 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
</robot>
