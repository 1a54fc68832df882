<?xml version="1.0"?>
<!-- A small RRP test arm: two revolute joints (shoulder yaw, elbow pitch) and a prismatic
     tool slide, so that the CLI is exercised on a URDF path with mixed joint units. -->
<robot name="rrp_arm">
  <link name="base"/>
  <link name="upper"/>
  <link name="fore"/>
  <link name="slide"/>
  <link name="tool"/>
  <joint name="yaw" type="revolute">
    <parent link="base"/>
    <child link="upper"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="2"/>
  </joint>
  <joint name="pitch" type="revolute">
    <parent link="upper"/>
    <child link="fore"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="50" velocity="2"/>
  </joint>
  <joint name="extend" type="prismatic">
    <parent link="fore"/>
    <child link="slide"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0.0" upper="0.3" effort="100" velocity="0.5"/>
  </joint>
  <joint name="flange" type="fixed">
    <parent link="slide"/>
    <child link="tool"/>
    <origin xyz="0.05 0 0" rpy="0 0 0"/>
  </joint>
</robot>
