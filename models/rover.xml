<!--
  Four-wheel rover for the RC-SMFLC slope scenarios (Tzafestas & Rigatos 1999, Section 6.2).

  No free joint here: rcsmflc.terrain.build_world attaches this model to the arena and adds
  one.  Frame: x forward, y left, z up; the chassis origin sits at axle height.

  Masses (MuJoCo computes the inertias from the geoms):
    chassis  34.0 kg  box 0.70 x 0.40 x 0.10 m, centred at axle height  -> CoM 0.15 m above
                      ground, far below the 0.35 m half wheelbase, so nothing the motors do
                      can pitch it over (wheel reaction torque 4 x 8 = 32 N m against
                      m g L/2 = 40 x 9.81 x 0.35 = 137 N m of restoring moment).
    wheels   4 x 1.5 kg  discs r = 0.15 m: spin inertia 0.5 m r^2 = 0.016875 kg m^2 each,
                      reflected inertia I_R = 4 x 0.016875 / 0.15^2 = 3.0 kg.
    total    40.0 kg
  Geometry: wheelbase 0.70 m (x = +-0.35), track 0.60 m (y = +-0.30), wheel radius 0.15 m.

  Motor torque limit tau_max (per wheel), sized for a 15 % grade at 4.2 m/s:
    grade force   m g sin(atan 0.15) = 40 x 9.81 x 0.1483          = 58.2 N
    rolling loss  wheel joint damping b = 0.01 N m s/rad at w = 4.2/0.15 = 28 rad/s:
                  4 x 0.28 N m / 0.15 m                              =  7.5 N  (c_rr ~ 0.019)
    needed        65.7 N  ->  65.7 x 0.15 / 4                        =  2.46 N m per wheel
    chosen        tau_max = 8 N m  ->  4 x 8 / 0.15 = 213 N total, 3.2x the need: the same
                  grade with a 40 kg payload (124 N) still leaves ~1 m/s^2 of acceleration.
  Traction: 53 N per wheel at tau_max against ~98 N normal load: friction 1.0 leaves margin.

  Contacts: the wheels touch the ground through spheres (radius = wheel radius).  A sphere
  gives one well-defined contact point on boxes and heightfields; a flat cylinder's line
  contact makes the contact point wander across the tread and rocks the chassis in roll.
  The cylinder geoms are visual and carry the wheel mass and disc inertia.
-->
<mujoco model="rover">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="rover">
      <default class="wheel_visual">
        <geom type="cylinder" size="0.15 0.04" zaxis="0 1 0" mass="1.5"
              contype="0" conaffinity="0" group="1" rgba="0.15 0.15 0.15 1"/>
      </default>
      <default class="wheel_contact">
        <!-- mass 0: the visual disc carries the wheel's mass and inertia -->
        <geom type="sphere" size="0.15" mass="0" friction="1.0 0.005 0.0001"
              group="3" rgba="0.8 0.3 0.3 0.3"/>
      </default>
      <default class="wheel_hinge">
        <!-- the damping is the rover's rolling loss (see the comment at the top) -->
        <joint type="hinge" axis="0 1 0" damping="0.01"/>
      </default>
      <default class="wheel_motor">
        <motor ctrlrange="-8 8" forcerange="-8 8" gear="1"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="chassis" childclass="rover">
      <geom name="chassis" type="box" size="0.35 0.20 0.05" mass="34"
            friction="0.6 0.005 0.0001" rgba="0.85 0.55 0.1 1"/>
      <site name="imu" pos="0 0 0" size="0.02"/>

      <body name="wheel_fl" pos="0.35 0.30 0">
        <joint name="wheel_fl" class="wheel_hinge"/>
        <geom name="wheel_fl_disc" class="wheel_visual"/>
        <geom name="wheel_fl" class="wheel_contact"/>
      </body>
      <body name="wheel_fr" pos="0.35 -0.30 0">
        <joint name="wheel_fr" class="wheel_hinge"/>
        <geom name="wheel_fr_disc" class="wheel_visual"/>
        <geom name="wheel_fr" class="wheel_contact"/>
      </body>
      <body name="wheel_rl" pos="-0.35 0.30 0">
        <joint name="wheel_rl" class="wheel_hinge"/>
        <geom name="wheel_rl_disc" class="wheel_visual"/>
        <geom name="wheel_rl" class="wheel_contact"/>
      </body>
      <body name="wheel_rr" pos="-0.35 -0.30 0">
        <joint name="wheel_rr" class="wheel_hinge"/>
        <geom name="wheel_rr_disc" class="wheel_visual"/>
        <geom name="wheel_rr" class="wheel_contact"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <!-- positive torque about +y turns the wheel so that the rover rolls towards +x -->
    <motor name="wheel_fl" joint="wheel_fl" class="wheel_motor"/>
    <motor name="wheel_fr" joint="wheel_fr" class="wheel_motor"/>
    <motor name="wheel_rl" joint="wheel_rl" class="wheel_motor"/>
    <motor name="wheel_rr" joint="wheel_rr" class="wheel_motor"/>
  </actuator>

  <sensor>
    <!-- chassis velocity in the chassis frame: component 0 is the forward speed -->
    <velocimeter name="forward_vel" site="imu"/>
    <framepos name="chassis_pos" objtype="site" objname="imu"/>
    <framequat name="chassis_quat" objtype="site" objname="imu"/>
    <jointvel name="wheel_fl_vel" joint="wheel_fl"/>
    <jointvel name="wheel_fr_vel" joint="wheel_fr"/>
    <jointvel name="wheel_rl_vel" joint="wheel_rl"/>
    <jointvel name="wheel_rr_vel" joint="wheel_rr"/>
  </sensor>
</mujoco>
