<?xml version="1.0"?>
<!--
  A one-link arm with a thin, fast link, for the validator's certification test
  (tests/validate.rs): a 0.3 m link of 4 mm x 4 mm section turning about z at up to 50 rad/s.
  Not a real robot: its numbers are chosen so that two such links can pass through each other
  between two 5 ms samples at a speed the URDF allows.
-->
<robot name="thin_arm">
  <link name="base_link"/>

  <link name="link_1">
    <collision>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <geometry><box size="0.3 0.004 0.004"/></geometry>
    </collision>
  </link>

  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="1" velocity="50"/>
  </joint>

  <link name="tool"/>

  <joint name="tool_joint" type="fixed">
    <parent link="link_1"/>
    <child link="tool"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
  </joint>
</robot>
