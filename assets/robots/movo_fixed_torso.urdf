<?xml version="1.0"?>
<!--
  Kinova MOVO with its torso lift held fixed: DERIVED from movo.urdf (same links, shapes, arms and
  numbers; see that file's header, copied below, for where every number comes from). One change:

  * linear_joint (the torso's prismatic lift, 0 to 0.472 m) is a FIXED joint at a lift of
    0.10 m: its origin z is 0.3938763 + 0.10 = 0.4938763 m; its axis and limits are gone.

  Why: a scenario robot is the chain base_link -> left_ee_link (or -> right_ee_link) of this file,
  with base_link the URDF root (the chassis centre on the floor). With the lift movable, each
  arm's chain would hold its own copy of the one torso joint (8 joints, two lifts that could
  disagree); with it fixed, each chain is the arm's 7 joints and the chassis (base_link), the
  fixed column (linear_actuator_fixed_link), the upper body (linear_actuator_link) and both arm
  mounts (left_/right_base_link) are rigid bodies of each arm's robot (motion's World::add_robot
  takes the base link, the chain's links and links attached to them by fixed joints), so the whole
  MOVO moves with its base pose (a move_base event or base_steps) instead of leaving static
  obstacles behind.
  The 0.10 m lift is movo_tables.toml's (arm mounts 0.8500 m above the floor; with grocery.toml's
  tables at 0.75 m the grasps are at z 0.83-0.98 m, within 0.13 m of the mounts' height). In this file the column (z 0.3262-0.9262 m) and the
  upper body box (z 0.4701-0.9501 m at this lift) overlap, as the real telescoping torso does;
  they are rigid to each other (one link group), so the pair is never checked.
-->
<!-- movo.urdf's header (unchanged):
  Kinova MOVO: holonomic base, linear torso lift and two Jaco2 7-DOF spherical-wrist arms, written
  for Relay from published numbers. Primitive collision shapes only; no vendor meshes. Link and
  joint names are those of Kinova's movo_description (Kinovarobotics/kinova-movo,
  movo_common/movo_description), arms prefixed left_ and right_, so that a left-arm chain
  (base_link -> left_ee_link) and a right-arm chain (base_link -> right_ee_link) come from this one
  file. The holonomic base's planar pose is not a joint here: a scenario places base_link (per
  step, for a mobile base). The head (pan-tilt, Kinect) and the grippers' finger joints are not
  modelled.

  Where every number comes from (all movo_description, urdf/...)
  * Base: movo_components/movo_base.urdf.xacro. base_link is the chassis centre projected on the
    floor; base_chassis_joint (fixed) z 0.0762 (the wheel radius) to base_chassis_link;
    linear_actuator_fixed_joint (fixed, identity) to linear_actuator_fixed_link (the fixed
    column); linear_joint, PRISMATIC along z, xyz 0.0771402 0 0.3938763, 0 to 0.472 m,
    velocity 0.20 m/s, effort 1000 N, to linear_actuator_link (the moving upper body).
    The thesis quotes the torso at 1,100-1,580 mm, a 480 mm travel; the description's 472 mm is
    used.
  * Arm mounts: movo.urdf.xacro (MOVO_HAS_KINOVA_ARM_7DOF): right_kinova_joint and
    left_kinova_joint (fixed) on linear_actuator_link at xyz 0.0261046 -0.13335 0.2799937 (right)
    and 0.0261046 0.13335 0.2799937 (left), both rpy -pi/2 0 -pi/2. movo.urdf.xacro writes pi as
    3.14159; we write the exact value (a 1.3e-6 rad difference).
  * Arms: manipulation/jaco/jaco_7dof.urdf.xacro (MOVO's own Jaco2 7-DOF description, which
    differs from kinova-ros's j2s7s300 in its frames and in having no 0.0016 m offset at joint 2):
    shoulder_pan_joint xyz 0 0 0.0625 rpy 0 pi 0; shoulder_lift_joint xyz 0 0 -0.11875
    rpy pi/2 0 0; arm_half_joint xyz 0 -0.205 0 rpy -pi/2 0 0; elbow_joint xyz 0 0 -0.205
    rpy -pi/2 0 0; wrist_spherical_1_joint xyz 0 0.2073 -0.0114 rpy pi/2 pi 0;
    wrist_spherical_2_joint xyz 0 0 -0.10375 rpy -pi/2 0 0; wrist_3_joint xyz 0 0.10375 0
    rpy pi/2 pi 0; ee_fixed_joint (fixed) xyz 0 0 -0.16 rpy pi pi/2 0 to ee_link. All axes z.
    Position limits +-pi (shoulder_pan, arm_half, wrist_spherical_1, wrist_3), +-2.238
    (shoulder_lift), +-2.809 (elbow), +-2.78 (wrist_spherical_2) rad; velocity 0.691150384 rad/s
    (39.6 deg/s, joints 1-4) and 0.921533845 rad/s (52.8 deg/s, joints 5-7).
    Effort: movo_description's 18000-60000 are Gazebo placeholders; we write 40, 80, 40, 40, 20,
    20, 20 N m as in jaco2_7dof.urdf (UNVERIFIED there too; not used by Relay's planning).
  * Tool frames: left_ee_link / right_ee_link, 0.16 m beyond the wrist (movo_description mounts
    the grippers 0.16 m back from ee_link, so ee_link is the fingertip centre).
  * Collision shapes: estimated by us, not from Kinova data or meshes. base_link: the published
    508 x 810 mm footprint (x 0.810 forward, y 0.508; the laser scanners sit at x +-0.3375) as a
    box 0.35 m high from 0.03 m above the floor; the fixed column a box 0.20 x 0.24 x 0.60 m; the
    moving upper body a box 0.22 x 0.22 x 0.48 m behind the arm mounts; the arms as in
    jaco2_7dof.urdf (capsules along each link, radii 0.05 / 0.045 / 0.04 / 0.035 m, the hand a
    cylinder r 0.05 m over the first 0.10 m beyond the wrist).
  * No inertials.
-->
<robot name="movo">
  <!-- footprint: chassis centre on the floor -->
  <link name="base_link">
    <collision>
      <origin xyz="0 0 0.205" rpy="0 0 0"/>
      <geometry><box size="0.81 0.508 0.35"/></geometry>
    </collision>
  </link>

  <link name="base_chassis_link"/>

  <joint name="base_chassis_joint" type="fixed">
    <parent link="base_link"/>
    <child link="base_chassis_link"/>
    <origin xyz="0 0 0.0762" rpy="0 0 0"/>
  </joint>

  <link name="linear_actuator_fixed_link">
    <collision>
      <origin xyz="0 0 0.55" rpy="0 0 0"/>
      <geometry><box size="0.2 0.24 0.6"/></geometry>
    </collision>
  </link>

  <joint name="linear_actuator_fixed_joint" type="fixed">
    <parent link="base_chassis_link"/>
    <child link="linear_actuator_fixed_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <link name="linear_actuator_link">
    <collision>
      <origin xyz="-0.09 0 0.14" rpy="0 0 0"/>
      <geometry><box size="0.22 0.22 0.48"/></geometry>
    </collision>
  </link>

  <!-- was: type="prismatic", origin z 0.3938763, axis 0 0 1, limit 0..0.472 m. Fixed here at
       the lift 0.10 m: origin z = 0.3938763 + 0.10 = 0.4938763. -->
  <joint name="linear_joint" type="fixed">
    <parent link="linear_actuator_fixed_link"/>
    <child link="linear_actuator_link"/>
    <origin xyz="0.0771402 0 0.4938763" rpy="0 0 0"/>
  </joint>

  <!-- right arm -->
  <link name="right_base_link">
    <collision>
      <origin xyz="0 0 0.03125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.0625"/></geometry>
    </collision>
  </link>

  <joint name="right_kinova_joint" type="fixed">
    <parent link="linear_actuator_link"/>
    <child link="right_base_link"/>
    <origin xyz="0.0261046 -0.13335 0.2799937" rpy="-1.5707963267948966 0 -1.5707963267948966"/>
  </joint>

  <link name="right_shoulder_link">
    <collision>
      <origin xyz="0 0 -0.059375" rpy="0 3.141592653589793 0"/>
      <geometry><cylinder radius="0.05" length="0.11875"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 -0.11875" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
  </link>

  <joint name="right_shoulder_pan_joint" type="revolute">
    <parent link="right_base_link"/>
    <child link="right_shoulder_link"/>
    <origin xyz="0 0 0.0625" rpy="0 3.141592653589793 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="40" velocity="0.691150384"/>
  </joint>

  <link name="right_arm_half_1_link">
    <collision>
      <origin xyz="0 -0.1025 0" rpy="0 1.5707963267948966 -1.5707963267948966"/>
      <geometry><cylinder radius="0.045" length="0.205"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 -0.205 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
    </collision>
  </link>

  <joint name="right_shoulder_lift_joint" type="revolute">
    <parent link="right_shoulder_link"/>
    <child link="right_arm_half_1_link"/>
    <origin xyz="0 0 -0.11875" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.238" upper="2.238" effort="80" velocity="0.691150384"/>
  </joint>

  <link name="right_arm_half_2_link">
    <collision>
      <origin xyz="0 0 -0.1025" rpy="0 3.141592653589793 0"/>
      <geometry><cylinder radius="0.045" length="0.205"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 -0.205" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
    </collision>
  </link>

  <joint name="right_arm_half_joint" type="revolute">
    <parent link="right_arm_half_1_link"/>
    <child link="right_arm_half_2_link"/>
    <origin xyz="0 -0.205 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="40" velocity="0.691150384"/>
  </joint>

  <link name="right_forearm_link">
    <collision>
      <origin xyz="0 0.10365 -0.0057" rpy="0 1.62573375483114 1.5707963267948966"/>
      <geometry><cylinder radius="0.04" length="0.207613222122292"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.04"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0.2073 -0.0114" rpy="0 0 0"/>
      <geometry><sphere radius="0.04"/></geometry>
    </collision>
  </link>

  <joint name="right_elbow_joint" type="revolute">
    <parent link="right_arm_half_2_link"/>
    <child link="right_forearm_link"/>
    <origin xyz="0 0 -0.205" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.809" upper="2.809" effort="40" velocity="0.691150384"/>
  </joint>

  <link name="right_wrist_spherical_1_link">
    <collision>
      <origin xyz="0 0 -0.051875" rpy="0 3.141592653589793 0"/>
      <geometry><cylinder radius="0.035" length="0.10375"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.035"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 -0.10375" rpy="0 0 0"/>
      <geometry><sphere radius="0.035"/></geometry>
    </collision>
  </link>

  <joint name="right_wrist_spherical_1_joint" type="revolute">
    <parent link="right_forearm_link"/>
    <child link="right_wrist_spherical_1_link"/>
    <origin xyz="0 0.2073 -0.0114" rpy="1.5707963267948966 3.141592653589793 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="20" velocity="0.921533845"/>
  </joint>

  <link name="right_wrist_spherical_2_link">
    <collision>
      <origin xyz="0 0.051875 0" rpy="0 1.5707963267948966 1.5707963267948966"/>
      <geometry><cylinder radius="0.035" length="0.10375"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.035"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0.10375 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.035"/></geometry>
    </collision>
  </link>

  <joint name="right_wrist_spherical_2_joint" type="revolute">
    <parent link="right_wrist_spherical_1_link"/>
    <child link="right_wrist_spherical_2_link"/>
    <origin xyz="0 0 -0.10375" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.78" upper="2.78" effort="20" velocity="0.921533845"/>
  </joint>

  <link name="right_wrist_3_link">
    <collision>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.1"/></geometry>
    </collision>
  </link>

  <joint name="right_wrist_3_joint" type="revolute">
    <parent link="right_wrist_spherical_2_link"/>
    <child link="right_wrist_3_link"/>
    <origin xyz="0 0.10375 0" rpy="1.5707963267948966 3.141592653589793 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="20" velocity="0.921533845"/>
  </joint>

  <!-- tool frame: fingertip centre -->
  <link name="right_ee_link"/>

  <joint name="right_ee_fixed_joint" type="fixed">
    <parent link="right_wrist_3_link"/>
    <child link="right_ee_link"/>
    <origin xyz="0 0 -0.16" rpy="3.141592653589793 1.5707963267948966 0"/>
  </joint>

  <!-- left arm -->
  <link name="left_base_link">
    <collision>
      <origin xyz="0 0 0.03125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.0625"/></geometry>
    </collision>
  </link>

  <joint name="left_kinova_joint" type="fixed">
    <parent link="linear_actuator_link"/>
    <child link="left_base_link"/>
    <origin xyz="0.0261046 0.13335 0.2799937" rpy="-1.5707963267948966 0 -1.5707963267948966"/>
  </joint>

  <link name="left_shoulder_link">
    <collision>
      <origin xyz="0 0 -0.059375" rpy="0 3.141592653589793 0"/>
      <geometry><cylinder radius="0.05" length="0.11875"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 -0.11875" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
  </link>

  <joint name="left_shoulder_pan_joint" type="revolute">
    <parent link="left_base_link"/>
    <child link="left_shoulder_link"/>
    <origin xyz="0 0 0.0625" rpy="0 3.141592653589793 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="40" velocity="0.691150384"/>
  </joint>

  <link name="left_arm_half_1_link">
    <collision>
      <origin xyz="0 -0.1025 0" rpy="0 1.5707963267948966 -1.5707963267948966"/>
      <geometry><cylinder radius="0.045" length="0.205"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 -0.205 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
    </collision>
  </link>

  <joint name="left_shoulder_lift_joint" type="revolute">
    <parent link="left_shoulder_link"/>
    <child link="left_arm_half_1_link"/>
    <origin xyz="0 0 -0.11875" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.238" upper="2.238" effort="80" velocity="0.691150384"/>
  </joint>

  <link name="left_arm_half_2_link">
    <collision>
      <origin xyz="0 0 -0.1025" rpy="0 3.141592653589793 0"/>
      <geometry><cylinder radius="0.045" length="0.205"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 -0.205" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
    </collision>
  </link>

  <joint name="left_arm_half_joint" type="revolute">
    <parent link="left_arm_half_1_link"/>
    <child link="left_arm_half_2_link"/>
    <origin xyz="0 -0.205 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="40" velocity="0.691150384"/>
  </joint>

  <link name="left_forearm_link">
    <collision>
      <origin xyz="0 0.10365 -0.0057" rpy="0 1.62573375483114 1.5707963267948966"/>
      <geometry><cylinder radius="0.04" length="0.207613222122292"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.04"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0.2073 -0.0114" rpy="0 0 0"/>
      <geometry><sphere radius="0.04"/></geometry>
    </collision>
  </link>

  <joint name="left_elbow_joint" type="revolute">
    <parent link="left_arm_half_2_link"/>
    <child link="left_forearm_link"/>
    <origin xyz="0 0 -0.205" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.809" upper="2.809" effort="40" velocity="0.691150384"/>
  </joint>

  <link name="left_wrist_spherical_1_link">
    <collision>
      <origin xyz="0 0 -0.051875" rpy="0 3.141592653589793 0"/>
      <geometry><cylinder radius="0.035" length="0.10375"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.035"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 -0.10375" rpy="0 0 0"/>
      <geometry><sphere radius="0.035"/></geometry>
    </collision>
  </link>

  <joint name="left_wrist_spherical_1_joint" type="revolute">
    <parent link="left_forearm_link"/>
    <child link="left_wrist_spherical_1_link"/>
    <origin xyz="0 0.2073 -0.0114" rpy="1.5707963267948966 3.141592653589793 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="20" velocity="0.921533845"/>
  </joint>

  <link name="left_wrist_spherical_2_link">
    <collision>
      <origin xyz="0 0.051875 0" rpy="0 1.5707963267948966 1.5707963267948966"/>
      <geometry><cylinder radius="0.035" length="0.10375"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.035"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0.10375 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.035"/></geometry>
    </collision>
  </link>

  <joint name="left_wrist_spherical_2_joint" type="revolute">
    <parent link="left_wrist_spherical_1_link"/>
    <child link="left_wrist_spherical_2_link"/>
    <origin xyz="0 0 -0.10375" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.78" upper="2.78" effort="20" velocity="0.921533845"/>
  </joint>

  <link name="left_wrist_3_link">
    <collision>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.1"/></geometry>
    </collision>
  </link>

  <joint name="left_wrist_3_joint" type="revolute">
    <parent link="left_wrist_spherical_2_link"/>
    <child link="left_wrist_3_link"/>
    <origin xyz="0 0.10375 0" rpy="1.5707963267948966 3.141592653589793 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="20" velocity="0.921533845"/>
  </joint>

  <!-- tool frame: fingertip centre -->
  <link name="left_ee_link"/>

  <joint name="left_ee_fixed_joint" type="fixed">
    <parent link="left_wrist_3_link"/>
    <child link="left_ee_link"/>
    <origin xyz="0 0 -0.16" rpy="3.141592653589793 1.5707963267948966 0"/>
  </joint>
</robot>
