<?xml version="1.0"?>
<!--
  fixed_caster: a two-wheel differential drive whose caster is a sphere FIXED to the chassis
  and made frictionless by Gazebo tags, as many ROS descriptions write it (issue 28, case 1).
  Written for rcsmflc; it copies no published file, and no real robot's figures are claimed.

    mass          9.3 kg (chassis 8, two 0.6 kg wheels, 0.1 kg caster)
    wheels        r = 0.09 m, track 0.38 m, 3 N m motors (2 x 3 / 0.09 = 67 N of drive
                  against 9.3 x 9.81 x sin(atan 0.10) = 9.1 N on a 10 % grade)
    top speed     13 rad/s x 0.09 m = 1.17 m/s (<limit velocity>)
    caster        a 0.04 m sphere 0.24 m ahead of the axle, fixed (no joint), carrying about a
                  quarter of the weight (the centre of mass is 6 cm ahead of the axle)

  The caster's <gazebo> tags give it mu1 = mu2 = 0 (the element form): in Gazebo it slides
  without friction, and rcsmflc gives its contact with the ground MuJoCo's least friction, 1e-5
  (rover.gazebo_friction, on by default).  The wheels' tags (the attribute form, <mu1 value=.../>) give mu1 0.5 along
  and mu2 50 across: MuJoCo cannot orient a sphere's friction by the wheel, so the smaller, 0.5,
  is used in every direction, said in one warning (with kp/kd, ignored).  With
  rover.gazebo_friction = false the caster drags with the ground's friction 1.0 (about 23 N).
  Layout as models/diffbot.urdf: the centre of mass ahead of the axle holds the heading.
-->
<robot name="fixed_caster">
  <material name="body"><color rgba="0.75 0.2 0.2 1"/></material>
  <material name="tyre"><color rgba="0.08 0.08 0.08 1"/></material>
  <material name="steel"><color rgba="0.7 0.7 0.72 1"/></material>

  <link name="base_footprint"/>
  <link name="base_link">
    <inertial>
      <origin xyz="0.07 0 0.04"/>
      <mass value="8"/>
      <!-- solid box 0.44 x 0.32 x 0.10 m -->
      <inertia ixx="0.074933" ixy="0" ixz="0" iyy="0.135733" iyz="0" izz="0.197333"/>
    </inertial>
    <visual name="chassis">
      <origin xyz="0.07 0 0.04"/>
      <geometry><box size="0.44 0.32 0.10"/></geometry>
      <material name="body"/>
    </visual>
    <collision name="chassis">
      <origin xyz="0.07 0 0.04"/>
      <geometry><box size="0.44 0.32 0.10"/></geometry>
    </collision>
  </link>
  <joint name="base_joint" type="fixed">
    <parent link="base_footprint"/><child link="base_link"/>
    <!-- base_link at the axle's height -->
    <origin xyz="0 0 0.09"/>
  </joint>

  <link name="caster">
    <inertial>
      <mass value="0.1"/>
      <!-- solid sphere r = 0.04 m -->
      <inertia ixx="0.000064" ixy="0" ixz="0" iyy="0.000064" iyz="0" izz="0.000064"/>
    </inertial>
    <visual name="caster_ball">
      <geometry><sphere radius="0.04"/></geometry>
      <material name="steel"/>
    </visual>
    <collision name="caster_ball">
      <geometry><sphere radius="0.04"/></geometry>
    </collision>
  </link>
  <joint name="caster_joint" type="fixed">
    <parent link="base_link"/><child link="caster"/>
    <!-- the ball's bottom on the ground: 0.09 - 0.04 below the axle -->
    <origin xyz="0.24 0 -0.05"/>
  </joint>
  <!-- the element form of the Gazebo tags: a caster that slides -->
  <gazebo reference="caster">
    <mu1>0.0</mu1>
    <mu2>0.0</mu2>
  </gazebo>

  <link name="left_wheel">
    <inertial>
      <mass value="0.6"/>
      <!-- solid disc r = 0.09 m, 0.04 m wide, about its y axis -->
      <inertia ixx="0.001295" ixy="0" ixz="0" iyy="0.00243" iyz="0" izz="0.001295"/>
    </inertial>
    <visual name="left_tyre">
      <origin rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.09" length="0.04"/></geometry>
      <material name="tyre"/>
    </visual>
    <collision name="left_tyre">
      <origin rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.09" length="0.04"/></geometry>
    </collision>
  </link>
  <joint name="left_wheel_joint" type="continuous">
    <parent link="base_link"/><child link="left_wheel"/>
    <origin xyz="0 0.19 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="3" velocity="13"/>
    <dynamics damping="0.005" friction="0"/>
  </joint>
  <!-- the attribute form of the Gazebo tags -->
  <gazebo reference="left_wheel">
    <mu1 value="0.5"/>
    <mu2 value="50"/>
    <kp value="1000000.0"/>
    <kd value="100.0"/>
  </gazebo>

  <link name="right_wheel">
    <inertial>
      <mass value="0.6"/>
      <!-- solid disc r = 0.09 m, 0.04 m wide, about its y axis -->
      <inertia ixx="0.001295" ixy="0" ixz="0" iyy="0.00243" iyz="0" izz="0.001295"/>
    </inertial>
    <visual name="right_tyre">
      <origin rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.09" length="0.04"/></geometry>
      <material name="tyre"/>
    </visual>
    <collision name="right_tyre">
      <origin rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.09" length="0.04"/></geometry>
    </collision>
  </link>
  <joint name="right_wheel_joint" type="continuous">
    <parent link="base_link"/><child link="right_wheel"/>
    <origin xyz="0 -0.19 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="3" velocity="13"/>
    <dynamics damping="0.005" friction="0"/>
  </joint>
  <!-- the attribute form of the Gazebo tags -->
  <gazebo reference="right_wheel">
    <mu1 value="0.5"/>
    <mu2 value="50"/>
    <kp value="1000000.0"/>
    <kd value="100.0"/>
  </gazebo>

</robot>
