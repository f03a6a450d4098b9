<?xml version="1.0"?>
<!--
  The two-link arm of Section 5 of Su & Zheng (2011), Eq. (15):
    p = (p1, ..., p6) = (8.77, 0.51, 0.76, 0.62, 74.48, 6.174), SI units.
  The arm swings in the x-z plane about y axes and hangs straight down
  (along -z) at q = 0; gravity is Pinocchio's default, 9.81 m/s^2 along -z.
  A rigid 2R chain always has p3 = p4; the difference p3 - p4 = 0.14 comes
  from a transmission rotor on link 1 at the elbow that spins at
  rho * q2 relative to link 1 (a mimic joint, rho = 0.5), adding
  I_r [[1, rho], [rho, rho^2]] to M with I_r = 0.56 kg m^2. Every value
  below is derived in docs/paper_arm.md; the decimal strings are the
  shortest that round-trip the derived doubles.
-->
<robot name="paper_2dof">
  <material name="base_grey"><color rgba="0.35 0.35 0.38 1"/></material>
  <material name="link1_blue"><color rgba="0.20 0.45 0.80 1"/></material>
  <material name="link2_orange"><color rgba="0.95 0.55 0.15 1"/></material>
  <material name="rotor_green"><color rgba="0.25 0.70 0.35 1"/></material>

  <link name="base">
    <visual>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><box size="0.3 0.3 0.2"/></geometry>
      <material name="base_grey"/>
    </visual>
  </link>

  <!-- m1 = 8 kg, l_c1 = (p5/g - (m2 + m_r) l1) / m1, I1 from p1. -->
  <link name="link1">
    <inertial>
      <origin xyz="0 0 -0.7464441368508958" rpy="0 0 0"/>
      <mass value="8.0"/>
      <inertia ixx="1.959235431994614" ixy="0" ixz="0"
               iyy="1.959235431994614" iyz="0" izz="0.05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.4051749271137026" rpy="0 0 0"/>
      <geometry><box size="0.08 0.08 0.8103498542274052"/></geometry>
      <material name="link1_blue"/>
    </visual>
  </link>

  <!-- m2 = 1 kg, l_c2 = p6 / (m2 g), l1 = p2 / (m2 l_c2),
       I2 = p4 - rho^2 I_r - m2 l_c2^2. -->
  <link name="link2">
    <inertial>
      <origin xyz="0 0 -0.6293577981651376" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.08390876188872992" ixy="0" ixz="0"
               iyy="0.08390876188872992" iyz="0" izz="0.01"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.6293577981651376" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 1.2587155963302752"/></geometry>
      <material name="link2_orange"/>
    </visual>
  </link>

  <!-- Transmission rotor: m_r = 1 kg on the elbow axis, I_r = 0.56 about
       its spin axis (y), 0.30 about the transverse axes (0.30 + 0.30 >
       0.56: the triangle inequality holds). -->
  <link name="rotor">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.3" ixy="0" ixz="0" iyy="0.56" iyz="0" izz="0.3"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.16" length="0.05"/></geometry>
      <material name="rotor_green"/>
    </visual>
    <visual>
      <origin xyz="0.12 0 0" rpy="0 0 0"/>
      <geometry><box size="0.06 0.07 0.03"/></geometry>
      <material name="base_grey"/>
    </visual>
  </link>

  <link name="tool"/>

  <joint name="joint1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793"
           effort="2000" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>

  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 -0.8103498542274052" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793"
           effort="2000" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>

  <joint name="rotor_joint" type="revolute">
    <parent link="link1"/>
    <child link="rotor"/>
    <origin xyz="0 -0.08 -0.8103498542274052" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <mimic joint="joint2" multiplier="0.5" offset="0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793"
           effort="2000" velocity="20"/>
  </joint>

  <joint name="tool_joint" type="fixed">
    <parent link="link2"/>
    <child link="tool"/>
    <origin xyz="0 0 -1.2587155963302752" rpy="0 0 0"/>
  </joint>
</robot>
