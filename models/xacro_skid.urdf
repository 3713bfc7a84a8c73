<?xml version="1.0"?>
<!--
  xacro_skid: a four-wheel skid-steer robot published as a .urdf that still holds xacro, with an
  argument its launch file would pass (issue 28, case 2): the links are named after
  $(arg namespace), which has no default here.  Written for rcsmflc; it copies no published
  file, and no real robot's figures are claimed.

    rcsmflc run rover-uphill \-\-robot models/xacro_skid.urdf \-\-set rover.xacro_args.namespace=bot_ \
        \-\-set speed.target_mps=1.2

  With the xacro extra installed the file is expanded as a .xacro would be (one stderr line says
  so), rover.xacro_args passed as name:=value; without the argument the error names it and the
  key that sets it (rover.xacro_args.namespace).

    mass          14 kg (chassis 12, four 0.5 kg wheels)
    wheels        r = 0.08 m, 0.05 m wide, track 0.38 m, wheelbase 0.28 m, 4 N m motors
                  (4 x 4 / 0.08 = 200 N of drive against 14 x 9.81 x sin(atan 0.10) = 13.7 N)
    top speed     20 rad/s x 0.08 m = 1.6 m/s (<limit velocity>)
-->
<robot name="xacro_skid" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:property name="ns" value="$(arg namespace)"/>
  <xacro:property name="wheel_r" value="0.08"/>
  <xacro:property name="wheel_w" value="0.05"/>
  <xacro:property name="wheel_m" value="0.5"/>

  <material name="green"><color rgba="0.2 0.6 0.3 1"/></material>
  <material name="tyre"><color rgba="0.08 0.08 0.08 1"/></material>

  <link name="${ns}base_footprint"/>
  <link name="${ns}base_link">
    <inertial>
      <origin xyz="0 0 0.03"/>
      <mass value="12"/>
      <!-- solid box 0.40 x 0.30 x 0.12 m -->
      <inertia ixx="${12 * (0.30**2 + 0.12**2) / 12}" ixy="0" ixz="0"
               iyy="${12 * (0.40**2 + 0.12**2) / 12}" iyz="0"
               izz="${12 * (0.40**2 + 0.30**2) / 12}"/>
    </inertial>
    <visual name="chassis">
      <origin xyz="0 0 0.03"/>
      <geometry><box size="0.40 0.30 0.12"/></geometry>
      <material name="green"/>
    </visual>
    <collision name="chassis">
      <origin xyz="0 0 0.03"/>
      <geometry><box size="0.40 0.30 0.12"/></geometry>
    </collision>
  </link>
  <joint name="${ns}base_joint" type="fixed">
    <parent link="${ns}base_footprint"/><child link="${ns}base_link"/>
    <origin xyz="0 0 ${wheel_r}"/>
  </joint>

  <xacro:macro name="wheel" params="name x y">
    <link name="${ns}${name}_wheel">
      <inertial>
        <mass value="${wheel_m}"/>
        <!-- solid disc about its y axis -->
        <inertia ixx="${wheel_m * (3 * wheel_r**2 + wheel_w**2) / 12}" ixy="0" ixz="0"
                 iyy="${wheel_m * wheel_r**2 / 2}" iyz="0"
                 izz="${wheel_m * (3 * wheel_r**2 + wheel_w**2) / 12}"/>
      </inertial>
      <visual name="${name}_tyre">
        <origin rpy="${pi / 2} 0 0"/>
        <geometry><cylinder radius="${wheel_r}" length="${wheel_w}"/></geometry>
        <material name="tyre"/>
      </visual>
      <collision name="${name}_tyre">
        <origin rpy="${pi / 2} 0 0"/>
        <geometry><cylinder radius="${wheel_r}" length="${wheel_w}"/></geometry>
      </collision>
    </link>
    <joint name="${ns}${name}_wheel_joint" type="continuous">
      <parent link="${ns}base_link"/><child link="${ns}${name}_wheel"/>
      <origin xyz="${x} ${y} 0"/>
      <axis xyz="0 1 0"/>
      <limit effort="4" velocity="20"/>
      <dynamics damping="0.005" friction="0"/>
    </joint>
  </xacro:macro>

  <xacro:wheel name="front_left" x="0.14" y="0.19"/>
  <xacro:wheel name="front_right" x="0.14" y="-0.19"/>
  <xacro:wheel name="rear_left" x="-0.14" y="0.19"/>
  <xacro:wheel name="rear_right" x="-0.14" y="-0.19"/>
</robot>
