<?xml version="1.0"?>
<robot name="statue">
  <link name="base"/>
  <link name="arm"/>
  <joint name="weld" type="fixed">
    <parent link="base"/>
    <child link="arm"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/>
  </joint>
</robot>
