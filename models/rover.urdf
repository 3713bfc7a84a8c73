<?xml version="1.0"?>
<!--
  The four-wheel rover of models/rover.xml as a URDF, for ROS and for `rcsmflc run ... \-\-robot`.

  Same links, masses, inertias, joint positions and axes, wheel radius, motor limits and wheel
  damping as the MJCF; tests/test_robot.py builds both and compares the compiled models, so the
  two files stay in step (edit both, or that test fails).

  Frame (REP-103): x forward, y left, z up; the chassis origin sits at axle height.
  Inertias are those MuJoCo computes from the MJCF's geoms:
    chassis  box 0.70 x 0.40 x 0.10 m, 34 kg:  I = m/12 (b^2 + c^2), ...
    wheel    disc r = 0.15 m, 0.08 m wide, 1.5 kg, spinning about y:
             I_yy = m r^2 / 2 = 0.016875,  I_xx = I_zz = m (3 r^2 + w^2) / 12 = 0.0092375 kg m^2
  Each wheel joint is continuous about +y (positive rotation rolls the rover towards +x), with
  the MJCF motor's torque limit as its effort (8 N m) and its rolling loss as damping.
  rcsmflc drives each wheel through a sphere of the collision cylinder's radius (one contact
  point, as models/rover.xml does).
-->
<robot name="rover">
  <material name="chassis_orange"><color rgba="0.85 0.55 0.1 1"/></material>
  <material name="tyre_black"><color rgba="0.15 0.15 0.15 1"/></material>

  <link name="chassis">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="34"/>
      <inertia ixx="0.48166666666666674" ixy="0" ixz="0" iyy="1.4166666666666663" iyz="0"
               izz="1.8416666666666666"/>
    </inertial>
    <visual name="chassis">
      <geometry><box size="0.70 0.40 0.10"/></geometry>
      <material name="chassis_orange"/>
    </visual>
    <collision name="chassis">
      <geometry><box size="0.70 0.40 0.10"/></geometry>
    </collision>
  </link>

  <link name="wheel_fl">
    <inertial>
      <mass value="1.5"/>
      <inertia ixx="0.0092375" ixy="0" ixz="0" iyy="0.016875" iyz="0" izz="0.0092375"/>
    </inertial>
    <visual name="wheel_fl_disc">
      <origin rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.15" length="0.08"/></geometry>
      <material name="tyre_black"/>
    </visual>
    <collision name="wheel_fl">
      <origin rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.15" length="0.08"/></geometry>
    </collision>
  </link>
  <link name="wheel_fr">
    <inertial>
      <mass value="1.5"/>
      <inertia ixx="0.0092375" ixy="0" ixz="0" iyy="0.016875" iyz="0" izz="0.0092375"/>
    </inertial>
    <visual name="wheel_fr_disc">
      <origin rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.15" length="0.08"/></geometry>
      <material name="tyre_black"/>
    </visual>
    <collision name="wheel_fr">
      <origin rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.15" length="0.08"/></geometry>
    </collision>
  </link>
  <link name="wheel_rl">
    <inertial>
      <mass value="1.5"/>
      <inertia ixx="0.0092375" ixy="0" ixz="0" iyy="0.016875" iyz="0" izz="0.0092375"/>
    </inertial>
    <visual name="wheel_rl_disc">
      <origin rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.15" length="0.08"/></geometry>
      <material name="tyre_black"/>
    </visual>
    <collision name="wheel_rl">
      <origin rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.15" length="0.08"/></geometry>
    </collision>
  </link>
  <link name="wheel_rr">
    <inertial>
      <mass value="1.5"/>
      <inertia ixx="0.0092375" ixy="0" ixz="0" iyy="0.016875" iyz="0" izz="0.0092375"/>
    </inertial>
    <visual name="wheel_rr_disc">
      <origin rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.15" length="0.08"/></geometry>
      <material name="tyre_black"/>
    </visual>
    <collision name="wheel_rr">
      <origin rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.15" length="0.08"/></geometry>
    </collision>
  </link>

  <joint name="wheel_fl" type="continuous">
    <parent link="chassis"/><child link="wheel_fl"/>
    <origin xyz="0.35 0.30 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="8" velocity="100"/>
    <dynamics damping="0.01" friction="0"/>
  </joint>
  <joint name="wheel_fr" type="continuous">
    <parent link="chassis"/><child link="wheel_fr"/>
    <origin xyz="0.35 -0.30 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="8" velocity="100"/>
    <dynamics damping="0.01" friction="0"/>
  </joint>
  <joint name="wheel_rl" type="continuous">
    <parent link="chassis"/><child link="wheel_rl"/>
    <origin xyz="-0.35 0.30 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="8" velocity="100"/>
    <dynamics damping="0.01" friction="0"/>
  </joint>
  <joint name="wheel_rr" type="continuous">
    <parent link="chassis"/><child link="wheel_rr"/>
    <origin xyz="-0.35 -0.30 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="8" velocity="100"/>
    <dynamics damping="0.01" friction="0"/>
  </joint>
</robot>
