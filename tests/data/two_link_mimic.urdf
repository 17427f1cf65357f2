<?xml version="1.0"?>
<robot name="two_link_mimic">
  <link name="base"/>
  <link name="upper">
    <inertial><origin xyz="0.5 0 0" rpy="0 0 0"/><mass value="10"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.9" iyz="0" izz="0.9"/></inertial>
  </link>
  <link name="lower">
    <inertial><origin xyz="0.4 0 0" rpy="0 0 0"/><mass value="5"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.3" iyz="0" izz="0.3"/></inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/>
    <origin xyz="0 0 1" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1.5" effort="1000" velocity="1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="lower"/>
    <origin xyz="1 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1000" velocity="1"/>
    <mimic joint="shoulder" multiplier="-0.5" offset="0.25"/>
  </joint>
</robot>
