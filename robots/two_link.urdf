<?xml version="1.0"?>
<!-- The planar two-link arm of [G] Sec. VI-A (the geometric paper): l1 = 0.29 m, l2 = 0.23 m,
     revolute joints about z, the tip frame at the end of link 2. Each link carries 1 kg at its
     middle (a slender rod) so that dynamics are defined; the stiffness studies do not use mass. -->
<robot name="two_link">
  <link name="base"/>
  <link name="link1">
    <inertial>
      <origin xyz="0.145 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="0.00700833" iyz="0" izz="0.00700833"/>
    </inertial>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.115 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="0.00440833" iyz="0" izz="0.00440833"/>
    </inertial>
  </link>
  <link name="tip"/>
  <joint name="joint1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265" upper="3.14159265" effort="100" velocity="10"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.29 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265" upper="3.14159265" effort="100" velocity="10"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="link2"/>
    <child link="tip"/>
    <origin xyz="0.23 0 0" rpy="0 0 0"/>
  </joint>
</robot>
