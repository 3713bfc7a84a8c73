<?xml version="1.0"?>
<!--
  A two-wheel differential-drive robot with a swivelling front caster: the second example robot
  for `rcsmflc run rover-uphill \-\-robot models/diffbot.urdf`, written as ROS packages write
  them (REP-103 frames, base_footprint on the ground, wheel joints about their link's z axis).

  Size: 18.9 kg (the rover: 40 kg), wheel radius 0.12 m (0.15), track 0.50 m, two driven
  wheels (four) with 5 N m motors (8): 2 x 5 / 0.12 = 83 N of drive, against the 18.9 x 9.81 x
  sin(atan 0.10) = 18.4 N a 10 % grade takes and the few newtons of rolling loss (damping).
  I_R = 2 x 0.5 x 1.2 x 0.12^2 / 0.12^2 = 1.2 kg.

  What rcsmflc makes of it (rcsmflc/robot.py):
  * wheels: left_wheel_joint and right_wheel_joint, continuous on base_link (welded to the root
    base_footprint) and turning about the chassis y axis (the right one's axis points to -y:
    its hinge is built about +y, the same joint);
  * not wheels: caster_swivel_joint (vertical axis) and caster_wheel_joint (its parent, the
    fork, swivels: it is not on the chassis); both passive, damped by their <dynamics>;
  * lidar_link: a massless frame fixed to base_link, with a visual mesh only.
  Layout, as a wheelchair's: driven wheels at the back, the caster in front, the centre of mass
  (7 cm ahead of the axle) between them.  Both wheels get the same torque and nothing steers,
  so the heading is held only by the axle's sideways grip: a robot whose centre of mass
  trails its axle is a Chaplygin sleigh running backwards, and its yaw diverges (doubling
  every ~0.1 s at 4.2 m/s, measured with the caster at the back); with the centre of mass
  ahead it runs straight.  The caster carries a third of the weight; full drive torque
  (2 x 5 N m) cannot lift it, even on +10 % (18.9 x 9.81 x 0.065 m = 12 N m of restoring
  moment).
-->
<robot name="diffbot">
  <material name="body_blue"><color rgba="0.2 0.35 0.7 1"/></material>
  <material name="tyre_black"><color rgba="0.1 0.1 0.1 1"/></material>
  <material name="metal_grey"><color rgba="0.6 0.6 0.62 1"/></material>

  <link name="base_footprint"/>

  <link name="base_link">
    <inertial>
      <origin xyz="0.08 0 0.03" rpy="0 0 0"/>
      <mass value="16"/>
      <!-- solid box 0.50 x 0.40 x 0.12 m -->
      <inertia ixx="0.23253333333333334" ixy="0" ixz="0" iyy="0.35253333333333337" iyz="0"
               izz="0.5466666666666667"/>
    </inertial>
    <visual name="base_shell">
      <origin xyz="0.08 0 0.03"/>
      <geometry><box size="0.50 0.40 0.12"/></geometry>
      <material name="body_blue"/>
    </visual>
    <collision name="base_shell">
      <origin xyz="0.08 0 0.03"/>
      <geometry><box size="0.50 0.40 0.12"/></geometry>
    </collision>
  </link>
  <joint name="base_joint" type="fixed">
    <parent link="base_footprint"/><child link="base_link"/>
    <origin xyz="0 0 0.12" rpy="0 0 0"/>
  </joint>

  <link name="left_wheel">
    <inertial>
      <mass value="1.2"/>
      <!-- disc r = 0.12 m, 0.05 m wide, about its link z axis -->
      <inertia ixx="0.00457" ixy="0" ixz="0" iyy="0.00457" iyz="0" izz="0.00864"/>
    </inertial>
    <visual name="left_tyre">
      <geometry><cylinder radius="0.12" length="0.05"/></geometry>
      <material name="tyre_black"/>
    </visual>
    <collision name="left_tyre">
      <geometry><cylinder radius="0.12" length="0.05"/></geometry>
    </collision>
  </link>
  <joint name="left_wheel_joint" type="continuous">
    <parent link="base_link"/><child link="left_wheel"/>
    <origin xyz="0 0.25 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="5" velocity="60"/>
    <dynamics damping="0.005" friction="0"/>
  </joint>

  <link name="right_wheel">
    <inertial>
      <mass value="1.2"/>
      <inertia ixx="0.00457" ixy="0" ixz="0" iyy="0.00457" iyz="0" izz="0.00864"/>
    </inertial>
    <visual name="right_tyre">
      <geometry><cylinder radius="0.12" length="0.05"/></geometry>
      <material name="tyre_black"/>
    </visual>
    <collision name="right_tyre">
      <geometry><cylinder radius="0.12" length="0.05"/></geometry>
    </collision>
  </link>
  <joint name="right_wheel_joint" type="continuous">
    <parent link="base_link"/><child link="right_wheel"/>
    <!-- mirrored: this link's z axis, the joint axis, points to the robot's right (-y) -->
    <origin xyz="0 -0.25 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="5" velocity="60"/>
    <dynamics damping="0.005" friction="0"/>
  </joint>

  <link name="caster_fork">
    <inertial>
      <origin xyz="-0.02 0 -0.02"/>
      <mass value="0.2"/>
      <inertia ixx="5.3e-5" ixy="0" ixz="0" iyy="5.3e-5" iyz="0" izz="5.3e-5"/>
    </inertial>
    <visual name="fork">
      <origin xyz="-0.02 0 -0.02"/>
      <geometry><box size="0.06 0.03 0.04"/></geometry>
      <material name="metal_grey"/>
    </visual>
  </link>
  <joint name="caster_swivel_joint" type="continuous">
    <parent link="base_link"/><child link="caster_fork"/>
    <origin xyz="0.26 0 -0.03" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <dynamics damping="0.02" friction="0"/>
  </joint>

  <link name="caster_wheel">
    <inertial>
      <mass value="0.3"/>
      <!-- solid sphere r = 0.05 m: 2/5 m r^2 -->
      <inertia ixx="3e-4" ixy="0" ixz="0" iyy="3e-4" iyz="0" izz="3e-4"/>
    </inertial>
    <visual name="caster_ball">
      <geometry><sphere radius="0.05"/></geometry>
      <material name="tyre_black"/>
    </visual>
    <collision name="caster_ball">
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
  </link>
  <joint name="caster_wheel_joint" type="continuous">
    <!-- trails the swivel axis by 4 cm: the caster lines up behind it when driving forward -->
    <parent link="caster_fork"/><child link="caster_wheel"/>
    <origin xyz="-0.04 0 -0.04" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.001" friction="0"/>
  </joint>

  <link name="lidar_link">
    <visual name="lidar">
      <geometry><mesh filename="meshes/diffbot_lidar.obj"/></geometry>
      <material name="metal_grey"/>
    </visual>
  </link>
  <joint name="lidar_joint" type="fixed">
    <parent link="base_link"/><child link="lidar_link"/>
    <origin xyz="0.22 0 0.125" rpy="0 0 0"/>
  </joint>
</robot>
