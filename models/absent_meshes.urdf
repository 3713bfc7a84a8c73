<?xml version="1.0"?>
<!--
  absent_meshes: a four-wheel skid-steer robot whose collision geometry, wheels included, is
  meshes in a ROS package that is not installed (package://absent_description/...), as a
  description downloaded without its package is (issue 28, case 3).  Written for rcsmflc; it
  copies no published file, and no real robot's figures are claimed.  Its visuals are
  primitives, so the recording draws it.

    rcsmflc run rover-uphill \-\-robot models/absent_meshes.urdf \
        \-\-set rover.missing_meshes=primitive \-\-set speed.target_mps=1.0

  By default (rover.missing_meshes = "strict") the run is refused naming the mesh and where the
  package was searched.  With "primitive" each wheel's mesh becomes a cylinder about its axle of
  the radius and width of a solid disc with its inertia (0.11 m x 0.07 m here) and the chassis'
  the box of its inertia's equivalent (0.50 x 0.36 x 0.14 m), listed in one warning.

    mass          26 kg (chassis 20, four 1.5 kg wheels)
    wheels        r = 0.11 m, track 0.46 m, wheelbase 0.34 m, 8 N m motors
                  (4 x 8 / 0.11 = 291 N of drive against 26 x 9.81 x sin(atan 0.10) = 25 N)
    top speed     12 rad/s x 0.11 m = 1.32 m/s (<limit velocity>)
-->
<robot name="absent_meshes">
  <material name="orange"><color rgba="0.9 0.5 0.1 1"/></material>
  <material name="tyre"><color rgba="0.08 0.08 0.08 1"/></material>

  <link name="base_footprint"/>
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.05"/>
      <mass value="20"/>
      <!-- solid box 0.50 x 0.36 x 0.14 m -->
      <inertia ixx="0.248667" ixy="0" ixz="0" iyy="0.449333" iyz="0" izz="0.632667"/>
    </inertial>
    <visual name="chassis">
      <origin xyz="0 0 0.05"/>
      <geometry><box size="0.50 0.36 0.14"/></geometry>
      <material name="orange"/>
    </visual>
    <collision name="chassis">
      <origin xyz="0 0 0.05"/>
      <geometry><mesh filename="package://absent_description/meshes/base.stl"/></geometry>
    </collision>
  </link>
  <joint name="base_joint" type="fixed">
    <parent link="base_footprint"/><child link="base_link"/>
    <!-- base_link at the axles' height -->
    <origin xyz="0 0 0.11"/>
  </joint>

  <link name="front_left_wheel">
    <inertial>
      <mass value="1.5"/>
      <!-- solid disc r = 0.11 m, 0.07 m wide, about its y axis -->
      <inertia ixx="0.00515" ixy="0" ixz="0" iyy="0.009075" iyz="0" izz="0.00515"/>
    </inertial>
    <visual name="front_left_tyre">
      <origin rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.11" length="0.07"/></geometry>
      <material name="tyre"/>
    </visual>
    <collision name="front_left_tyre">
      <geometry><mesh filename="package://absent_description/meshes/wheel.stl"/></geometry>
    </collision>
  </link>
  <joint name="front_left_wheel_joint" type="continuous">
    <parent link="base_link"/><child link="front_left_wheel"/>
    <origin xyz="0.17 0.23 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="8" velocity="12"/>
    <dynamics damping="0.005" friction="0"/>
  </joint>

  <link name="front_right_wheel">
    <inertial>
      <mass value="1.5"/>
      <!-- solid disc r = 0.11 m, 0.07 m wide, about its y axis -->
      <inertia ixx="0.00515" ixy="0" ixz="0" iyy="0.009075" iyz="0" izz="0.00515"/>
    </inertial>
    <visual name="front_right_tyre">
      <origin rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.11" length="0.07"/></geometry>
      <material name="tyre"/>
    </visual>
    <collision name="front_right_tyre">
      <geometry><mesh filename="package://absent_description/meshes/wheel.stl"/></geometry>
    </collision>
  </link>
  <joint name="front_right_wheel_joint" type="continuous">
    <parent link="base_link"/><child link="front_right_wheel"/>
    <origin xyz="0.17 -0.23 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="8" velocity="12"/>
    <dynamics damping="0.005" friction="0"/>
  </joint>

  <link name="rear_left_wheel">
    <inertial>
      <mass value="1.5"/>
      <!-- solid disc r = 0.11 m, 0.07 m wide, about its y axis -->
      <inertia ixx="0.00515" ixy="0" ixz="0" iyy="0.009075" iyz="0" izz="0.00515"/>
    </inertial>
    <visual name="rear_left_tyre">
      <origin rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.11" length="0.07"/></geometry>
      <material name="tyre"/>
    </visual>
    <collision name="rear_left_tyre">
      <geometry><mesh filename="package://absent_description/meshes/wheel.stl"/></geometry>
    </collision>
  </link>
  <joint name="rear_left_wheel_joint" type="continuous">
    <parent link="base_link"/><child link="rear_left_wheel"/>
    <origin xyz="-0.17 0.23 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="8" velocity="12"/>
    <dynamics damping="0.005" friction="0"/>
  </joint>

  <link name="rear_right_wheel">
    <inertial>
      <mass value="1.5"/>
      <!-- solid disc r = 0.11 m, 0.07 m wide, about its y axis -->
      <inertia ixx="0.00515" ixy="0" ixz="0" iyy="0.009075" iyz="0" izz="0.00515"/>
    </inertial>
    <visual name="rear_right_tyre">
      <origin rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.11" length="0.07"/></geometry>
      <material name="tyre"/>
    </visual>
    <collision name="rear_right_tyre">
      <geometry><mesh filename="package://absent_description/meshes/wheel.stl"/></geometry>
    </collision>
  </link>
  <joint name="rear_right_wheel_joint" type="continuous">
    <parent link="base_link"/><child link="rear_right_wheel"/>
    <origin xyz="-0.17 -0.23 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="8" velocity="12"/>
    <dynamics damping="0.005" friction="0"/>
  </joint>
</robot>
