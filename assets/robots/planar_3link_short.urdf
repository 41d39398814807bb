<?xml version="1.0"?>
<!--
  Short planar 3-link arm, written for Relay: links 0.12 m, 0.12 m, 0.06 m (reach 0.30 m); every
  joint revolutes about z in [-pi, pi]; the arm moves in the base's xy plane. Link i's frame sits
  on joint i; joint i+1 is link i's length along its x; the tool frame `tool` is at the tip of the
  last link, x along the last link. It stands in for the thesis's single-link arms of 0.3 m
  (ch. 3 SSG, regions and parallel cases): a 1-link arm's tool reaches only a circle, so two of
  them can never meet in a pose relation; this arm has the same 0.3 m reach and can place its
  tool anywhere in its disc with any heading.

  Where every number comes from
  * Reach 0.30 m and joint range [-pi, pi]: the thesis (ch. 3 case studies: single-link arms of
    0.3 m, joint range [-pi, pi]).
  * Link lengths 0.12, 0.12, 0.06 m: the proportions 2 : 2 : 1 of the thesis's 3-link arm
    (links [0.3, 0.3, 0.15] m), scaled to the 0.3 m reach. Our choice, not the thesis's.
  * Velocity 1.0 rad/s and effort 10 N m: NOT published (the thesis's planar arms are abstract);
    placeholders so that the joints are well formed, as in planar_3link.urdf.
  * Collision shapes: each link a box of its length x 0.02 x 0.02 m from joint to joint (the
    thesis treats the links as segments; 0.02 m is our choice of thickness, half of
    planar_3link.urdf's for links 2.5 times shorter).
  * No inertials.
-->
<robot name="planar_3link_short">
  <link name="base_link"/>

  <link name="link_1">
    <collision>
      <origin xyz="0.06 0 0" rpy="0 0 0"/>
      <geometry><box size="0.12 0.02 0.02"/></geometry>
    </collision>
  </link>

  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="10" velocity="1"/>
  </joint>

  <link name="link_2">
    <collision>
      <origin xyz="0.06 0 0" rpy="0 0 0"/>
      <geometry><box size="0.12 0.02 0.02"/></geometry>
    </collision>
  </link>

  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0.12 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="10" velocity="1"/>
  </joint>

  <link name="link_3">
    <collision>
      <origin xyz="0.03 0 0" rpy="0 0 0"/>
      <geometry><box size="0.06 0.02 0.02"/></geometry>
    </collision>
  </link>

  <joint name="joint_3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0.12 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="10" velocity="1"/>
  </joint>

  <!-- tool frame: tip of the last link -->
  <link name="tool"/>

  <joint name="tool_joint" type="fixed">
    <parent link="link_3"/>
    <child link="tool"/>
    <origin xyz="0.06 0 0" rpy="0 0 0"/>
  </joint>
</robot>
