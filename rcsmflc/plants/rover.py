"""The MuJoCo rover as a :class:`~rcsmflc.plants.base.Plant`: input = total driving force, output = speed.

The paper's model (49)-(51) is ``(m + I_R) dv/dt + I_R' v^2 + m g z'(s) = u`` with u the
longitudinal force.  Here u (N) becomes N equal wheel torques ``tau = u r / N`` (N the robot's
wheel motors), clipped to the motors' limit, and MuJoCo does the rest: contacts, rolling, the
terrain, the payload.  The robot is ``models/rover.xml`` or any URDF (:mod:`rcsmflc.plants.robot`).
Everything physical is read from the compiled model (mass, wheel radius, torque limit,
inertias, gravity), never typed in twice.

Per-step cost matters (the runner calls :meth:`RoverPlant.step` at every physics step), so
the step path uses precomputed sensor addresses, plain floats and no allocations: the
returned :class:`~rcsmflc.plants.base.Observation` is the plant's own, updated in place by the next
step (as MuJoCo's ``MjData`` is).  Per-step truth for logging is cheap to read:

* attributes ``torque_nm`` (per wheel, after clipping), ``last_saturated``, ``time_s``,
  ``steps``;
* ``pose_view``: a live read-only view ``[x, y, z, qw, qx, qy, qz]`` of the chassis pose;
  copy it into a preallocated log row (``log[k] = plant.pose_view``) and post-process with
  :func:`roll_pitch_from_quat` and ``profile.grade_at(x)`` (vectorised);
* :meth:`RoverPlant.roll_pitch_rad`, :meth:`RoverPlant.grade_under_robot` and
  :meth:`RoverPlant.pitch_error_rad` for a value now (about a microsecond each).

The measured speed is the chassis velocimeter's forward component (chassis frame), i.e. the
speed along the slope; the path coordinate reported as ``position_m`` is the chassis x (the
terrain's segments are laid out in x).  A step is one ``mj_step``, which evaluates the
sensors before it integrates: what :meth:`RoverPlant.step` returns is the state at the start
of that step, so the controller acts with a one-sample (one physics step) measurement delay,
as a digital controller does, and sample k of a run is the state at t = k dt.
"""

from __future__ import annotations

import logging
import math
import operator
from pathlib import Path

import mujoco
import numpy as np

from ..resources import DEFAULT_ROBOT_XML
from .base import Observation, PlantFault
from .robot import MjcfRobot, UrdfRobot, load_robot, mujoco_error
from .terrain import HALF_WIDTH_M, GradeProfile, build_world

#: chassis up-axis z-component below which the robot counts as flipped (60 deg of tilt)
FLIP_UP_Z = 0.5
#: speed at which the rolling loss is evaluated by the feasibility check, m/s (paper: 4.2)
NOMINAL_SPEED_MPS = 4.2
_PREFIX = "rover/"
_NOISE_BLOCK = 4096
#: a forward speed beyond this is a runaway simulation, not a robot (m/s)
RUNAWAY_SPEED_MPS = 50.0
#: MuJoCo's warning counters and the chassis' tilt are read every this many steps (0.13 s at
#: 2 ms): a robot takes longer than that to tip over, and a per-step read of both would cost
#: about 3 % of the physics step
_CHECK_EVERY = 64
#: MuJoCo's instability warnings, each a plant fault: MuJoCo itself carries on (it zeroes a
#: bad control, or resets the state unless auto-reset is off), so a run would go on with
#: torques or a state that are not the controller's
_WARNINGS = (
    (mujoco.mjtWarning.mjWARN_BADCTRL, "NaN/inf or huge control (MuJoCo mjWARN_BADCTRL: it "
                                       "zeroed the motors' torques)"),
    (mujoco.mjtWarning.mjWARN_BADQACC, "bad qacc (MuJoCo mjWARN_BADQACC: accelerations diverged)"),
    (mujoco.mjtWarning.mjWARN_BADQVEL, "NaN/inf or huge qvel (MuJoCo mjWARN_BADQVEL)"),
    (mujoco.mjtWarning.mjWARN_BADQPOS, "NaN/inf or huge qpos (MuJoCo mjWARN_BADQPOS)"),
)


class _UnstableWarnings(logging.Filter):
    """Drops MuJoCo's "simulation is unstable" log lines: the plant raises a PlantFault that
    names the same warning (the counters of ``_WARNINGS``), and the log line as well would be
    a second, unasked-for line on stderr."""

    def filter(self, record: logging.LogRecord) -> bool:
        return "The simulation is unstable" not in record.getMessage()


# the mujoco bindings log C-level warnings through absl's Python logger
logging.getLogger("absl").addFilter(_UnstableWarnings())


def roll_pitch_from_quat(quat_wxyz) -> tuple[np.ndarray, np.ndarray]:
    """Roll and pitch (rad) of unit quaternions ``[..., (w, x, y, z)]``, vectorised.

    Pitch is positive nose-up (the chassis x axis rising), roll positive left side up
    (right-handed about the chassis x axis).
    """
    q = np.asarray(quat_wxyz, dtype=float)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    # rows of the rotation matrix used: R[2,0], R[2,1], R[2,2]
    r20 = 2.0 * (x * z - w * y)
    r21 = 2.0 * (y * z + w * x)
    r22 = 1.0 - 2.0 * (x * x + y * y)
    return np.arctan2(r21, r22), np.arcsin(np.clip(r20, -1.0, 1.0))


def heading_from_quat(quat_wxyz) -> np.ndarray:
    """Heading (yaw of the chassis x axis about the world z axis, rad; 0 = +x, + = left) of
    unit quaternions ``[..., (w, x, y, z)]``, vectorised."""
    q = np.asarray(quat_wxyz, dtype=float)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    # R[1,0] and R[0,0]: the chassis x axis seen from above
    return np.arctan2(2.0 * (x * y + w * z), 1.0 - 2.0 * (y * y + z * z))


def check_feasible(
    profile: GradeProfile,
    total_mass_kg: float,
    max_force_n: float,
    rolling_loss_n: float,
    g: float = 9.81,
    *,
    friction: float = 1.0,
    tip_cross_grade: float = math.inf,
) -> None:
    """Raise ValueError if some segment's grade needs more force than the motors give, or
    its slope is beyond what the tyres' friction or the robot's track can hold.

    The steady force a segment needs is ``m g sin(atan(grade))`` plus the rolling loss
    uphill (minus it downhill, where the loss helps braking).  A slope whose steepest
    gradient ``hypot(grade, cross_grade)`` exceeds the tyres' ``friction`` slides the robot
    down it whatever the motors do; a ``|cross_grade|`` beyond ``tip_cross_grade`` (half
    track / height of the centre of mass) tips it over sideways.  The message names the worst
    segment (or, for a generated profile, the field it was generated from) and by how much
    the motors fall short.
    """
    for i, ((_, grade), cross) in enumerate(zip(profile.segments, profile.cross_grades)):
        if not cross:
            continue
        what = (f"terrain.segments[{i}].cross_grade = {cross:g}" if profile.generated_by is None
                else f"terrain.rolling_max_cross_grade: its generated segment {i} (cross grade "
                     f"{cross:g})")
        steepest = math.hypot(grade, cross)
        if steepest > friction:
            raise ValueError(f"{what} with grade {grade:g} makes a slope of {steepest:.3g} "
                             f"(dz/ds), beyond the tyres' friction {friction:g}: the robot "
                             f"would slide down it")
        if abs(cross) > tip_cross_grade:
            raise ValueError(f"{what} is beyond {tip_cross_grade:.3g}, where the robot tips "
                             f"over sideways (half track / height of its centre of mass)")
    worst = None
    for i, (_, grade) in enumerate(profile.segments):
        climb_n = total_mass_kg * g * math.sin(math.atan(grade))
        need_n = abs(climb_n) + (rolling_loss_n if climb_n > 0.0 else -rolling_loss_n)
        if need_n > max_force_n:
            short = (need_n - max_force_n) / need_n
            if worst is None or short > worst[0]:
                worst = (short, i, grade, need_n)
    if worst is not None:
        short, i, grade, need_n = worst
        what = (f"terrain.segments[{i}].grade = {grade:g}" if profile.generated_by is None
                else f"{profile.generated_by}: its generated segment {i} (grade {grade:g})")
        raise ValueError(
            f"{what} needs {need_n:.0f} N, motors give at most {max_force_n:.0f} N "
            f"({100.0 * short:.0f} % short)"
        )


# bound once: a module attribute lookup per physics step is measurable next to mj_step
_mj_step = mujoco.mj_step


class RoverPlant:
    """Wheeled robot on procedural terrain; input total force N, output forward speed m/s.

    Parameters
    ----------
    profile : GradeProfile
        The terrain (see :mod:`rcsmflc.plants.terrain`).
    terrain_kind : {"segments", "heightfield"}
    seed : int
        Seeds the terrain roughness and (through :meth:`reset`) the velocity noise.
    timestep_s : float
        Physics step = control sample, s.  2 ms is stable with margin for this model.
    payload_kg : float
        Extra mass on the chassis, unknown to the controller (not in ``nominal_mass_kg``).
    velocity_noise_std : float
        Standard deviation of the Gaussian noise added to the measured speed ``y``, m/s.
    robot : path or robot
        The robot: a file (``models/rover.xml``, or a ``.urdf``) or a robot of
        :func:`rcsmflc.plants.robot.load_robot` (for a URDF with a wheel override).  Its wheels are
        its motors (see :mod:`rcsmflc.plants.robot`).
    roughness_m, friction, width_m
        Passed to :func:`rcsmflc.plants.terrain.build_world`; leaving the width is a fault.
    require_feasible : bool
        Check the profile against the motors at construction (:meth:`check_feasible`).

    Attributes
    ----------
    dt_s, u_min, u_max : float
        Sample period (s) and force limits ``-/+ N tau_max / r`` (N).
    wheel_names : list of str
        The driven wheels: the robot's motors, in model order (N = their number).
    wheel_radius_m, nominal_mass_kg, reflected_inertia_kg, torque_limit_nm, g : float
        Read from the compiled model; ``reflected_inertia_kg`` is I_R = sum of the wheels'
        spin inertias / r^2 (the paper's I_R term); ``torque_limit_nm`` is the smallest
        motor limit (every wheel gets the same torque, so the weakest motor bounds them all).
    payload_kg, total_mass_kg : float
    wheel_damping_nms : float
        The wheels' joint damping summed, the model's rolling loss (``rolling_loss_n(v)``).
    robot : rcsmflc.plants.robot.MjcfRobot or rcsmflc.plants.robot.UrdfRobot
    model, data : mujoco.MjModel, mujoco.MjData
    """

    def __init__(
        self,
        profile: GradeProfile,
        terrain_kind: str = "segments",
        seed: int = 0,
        timestep_s: float = 0.002,
        payload_kg: float = 0.0,
        velocity_noise_std: float = 0.0,
        robot: str | Path | MjcfRobot | UrdfRobot = DEFAULT_ROBOT_XML,
        *,
        roughness_m: float = 0.0,
        friction: float = 1.0,
        require_feasible: bool = True,
        width_m: float = 2.0 * HALF_WIDTH_M,
    ) -> None:
        if not (math.isfinite(velocity_noise_std) and velocity_noise_std >= 0.0):
            raise ValueError(f"velocity_noise_std = {velocity_noise_std} must be >= 0")
        self.profile = profile
        self.terrain_kind = terrain_kind
        self.velocity_noise_std = float(velocity_noise_std)
        self.robot = robot if isinstance(robot, (MjcfRobot, UrdfRobot)) else load_robot(robot)
        self.mjcf_root = build_world(profile, terrain_kind, seed, timestep_s, payload_kg,
                                     self.robot.mjcf(), roughness_m=roughness_m,
                                     friction=friction, width_m=width_m)
        self.half_width_m = 0.5 * float(width_m)
        label = f"robot {self.robot.path}"
        try:
            self.model = m = mujoco.MjModel.from_xml_string(
                self.mjcf_root.to_xml_string(), assets=self.mjcf_root.get_assets())
        except ValueError as exc:  # a URDF's robot (an MJCF's compiled when loaded), the world
            raise ValueError(f"{label}: {mujoco_error(exc)}") from None
        self.data = mujoco.MjData(m)

        # -- physical parameters, from the compiled model --------------------------------
        # the wheels are the robot's motors; each names its hinge's contact sphere and sensor
        acts = [m.actuator(i) for i in range(m.nu) if m.actuator(i).name.startswith(_PREFIX)]
        if not acts:
            raise ValueError("robot: no wheel motors (one <motor> per wheel hinge)")
        self.wheel_names = [a.name[len(_PREFIX):] for a in acts]
        n = len(acts)
        limits = []
        for a in acts:
            if float(a.ctrlrange[1]) != -float(a.ctrlrange[0]) or not a.ctrlrange[1] > 0.0:
                raise ValueError(f"robot: motor {a.name[len(_PREFIX):]!r} needs a symmetric "
                                 f"ctrlrange, got {a.ctrlrange.tolist()}")
            limits.append(float(a.ctrlrange[1]))
        self.torque_limit_nm = min(limits)
        radii = {float(m.geom(a.name).size[0]) for a in acts}
        if len(radii) != 1:
            raise ValueError(f"robot: the wheels' contact spheres differ in radius: {sorted(radii)}")
        self.wheel_radius_m = radii.pop()
        # Within MuJoCo's range of meaningful values, everything derived below (I_R = sum I /
        # r^2, u_max = N tau / r) stays finite, and a torque beyond mjMAXVAL would be zeroed
        # by MuJoCo at the first step (mjWARN_BADCTRL).  A URDF's numbers are in far narrower
        # ranges already (rcsmflc.plants.robot); an MJCF's are not checked before this.
        for what, value, unit in (("wheel radius", self.wheel_radius_m, "m"),
                                  ("motor torque limit", self.torque_limit_nm, "N m")):
            if not mujoco.mjMINVAL <= value <= mujoco.mjMAXVAL:
                raise ValueError(f"{label}: {what} {value:g} {unit} must be in "
                                 f"[{mujoco.mjMINVAL:g}, {mujoco.mjMAXVAL:g}] (MuJoCo's range)")
        root_id = m.body(_PREFIX).id
        self.payload_kg = float(payload_kg)
        self.total_mass_kg = float(m.body_subtreemass[root_id])
        self.nominal_mass_kg = self.total_mass_kg - self.payload_kg
        dofs = [int(m.jnt_dofadr[a.trnid[0]]) for a in acts]
        self.reflected_inertia_kg = float(sum(m.dof_M0[d] for d in dofs)) / self.wheel_radius_m**2
        self.wheel_damping_nms = float(sum(m.dof_damping[d] for d in dofs))
        # Without the auto-reset a diverged state stays visible (NaN or runaway speed) to the
        # cheap checks in step(); with it MuJoCo would silently restart the robot at the origin.
        m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_AUTORESET
        self.g = float(-m.opt.gravity[2])
        self.dt_s = float(m.opt.timestep)
        self.u_max = n * self.torque_limit_nm / self.wheel_radius_m
        self.u_min = -self.u_max

        # -- step-path handles: addresses and live views, looked up once -------------------
        def adr(name: str) -> int:
            return int(m.sensor(_PREFIX + name).adr[0])

        self._adr_v = adr("forward_vel")          # x component = forward speed
        self._adr_pos = adr("chassis_pos")
        self._adr_quat = adr("chassis_quat")
        self._adr_wheels = [adr(w + "_vel") for w in self.wheel_names]
        if self._adr_quat != self._adr_pos + 3:
            raise ValueError("robot: chassis_quat must follow chassis_pos in <sensor>")
        #: the IMU's site (its frame is the chassis_pos / chassis_quat sensors'); the chassis is
        #: its body (the robot's first body)
        self.imu_site_id = int(m.site(_PREFIX + "imu").id)
        self._chassis_id = int(m.site_bodyid[self.imu_site_id])
        # indexing a memoryview gives a float in half the time of ndarray.item, and a view
        # taken once saves the bindings' new array per attribute read (data.qvel: 0.1 us)
        self._sensors = memoryview(self.data.sensordata)
        self._xmat = memoryview(self.data.xmat.reshape(-1))  # row-major, 9 per body
        self._qvel = memoryview(self.data.qvel)
        self._ctrl = self.data.ctrl
        self._rot_index = self._chassis_id * 9  # the chassis' R[0,0] in _xmat
        self._up_z_index = self._rot_index + 8  # R[2,2]
        # the counters of _WARNINGS, read in one call (6 us per check through data.warning[w])
        self._warn_mv = memoryview(self.data.warning.number)
        self._warn_pick = operator.itemgetter(*(int(w) for w, _ in _WARNINGS))
        # the robot's geoms that can touch the ground (the world's are body 0)
        self._touching = np.flatnonzero((m.geom_bodyid != 0) & ((m.geom_contype | m.geom_conaffinity) != 0))
        # their y in a flat view of geom_xpos (3 per geom), for the edge check
        self._geom_xpos = memoryview(self.data.geom_xpos.reshape(-1))
        self._touching_y = [3 * int(g) + 1 for g in self._touching]
        self.pose_view = self.data.sensordata[self._adr_pos:self._adr_pos + 7]
        self.pose_view.flags.writeable = False
        self._r_over_n = self.wheel_radius_m / n

        # -- the heading loop's handles: the sides of the wheels, the yaw inertia -----------
        mujoco.mj_forward(m, self.data)
        rot = self.data.xmat[self._chassis_id].reshape(3, 3)
        origin = self.data.xpos[self._chassis_id]
        # each wheel's centre in the chassis frame (columns: forward, left, up)
        wheel_c = np.array([(self.data.xpos[m.jnt_bodyid[a.trnid[0]]] - origin) @ rot
                            for a in acts])
        lateral = wheel_c[:, 1].tolist()
        #: per wheel, +1 on the right (y < 0) and -1 on the left: the sign a torque difference
        #: gets (+ turns left); 0 for a wheel on the centre line
        self.wheel_sides = np.array([(y < 0.0) - (y > 0.0) for y in lateral], dtype=float)
        self.steerable = bool(np.any(self.wheel_sides > 0) and np.any(self.wheel_sides < 0))
        self._right = [i for i, side in enumerate(self.wheel_sides) if side > 0]
        self._left = [i for i, side in enumerate(self.wheel_sides) if side < 0]
        self._centre = [i for i, side in enumerate(self.wheel_sides) if side == 0]
        self._ctrl_mv = memoryview(self.data.ctrl)
        self.half_track_m = float(np.mean(np.abs(lateral)))
        self._root_dof = int(m.jnt_dofadr[m.joint(_PREFIX + "root/").id])
        full = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, self.data, full)
        # yaw inertia of the whole robot about the chassis z axis (the free joint's 6th dof)
        self.yaw_inertia_kgm2 = float(full[self._root_dof + 5, self._root_dof + 5])
        com = self.data.subtree_com[root_id]
        # the centre of mass above the ground: above the chassis origin, plus the wheels'
        # contact spheres' reach below it
        depth_m = max(float(m.geom(a.name).size[0]) - float(z)
                      for a, z in zip(acts, wheel_c[:, 2]))
        self.com_height_m = float((com - origin) @ rot[:, 2]) + depth_m
        # how far ahead of the chassis origin the foremost ground contact (a wheel's or a
        # caster's centre) is: a grade's disturbance begins when that contact reaches it
        self.front_contact_m = max(
            (float((self.data.geom_xpos[g] - origin) @ rot[:, 0]) for g in self._touching),
            default=0.0)
        self.friction = float(friction)
        self.speed_clipped = 0

        if require_feasible:
            self.check_feasible(profile)
        self.reset(seed)

    # -- Plant protocol -------------------------------------------------------------------

    def reset(self, seed: int) -> Observation:
        """Back to the start pose at rest (x = 0.5 m); ``seed`` re-seeds the velocity noise."""
        mujoco.mj_resetData(self.model, self.data)
        # the sensors of the start state, for the first measurement
        mujoco.mj_forward(self.model, self.data)
        self._rng = np.random.default_rng(seed)
        self._tau = 0.0
        self._delta = 0.0
        self._lim = self.torque_limit_nm
        self.speed_clipped = 0
        # noise is drawn in blocks: one Generator call per step would cost more than the rest
        self._noisy = self.velocity_noise_std > 0.0
        self._noise = np.zeros(_NOISE_BLOCK)
        self._noise_i = _NOISE_BLOCK
        self.steps = 0
        self._check_at = _CHECK_EVERY
        self._warn_counts = self._warning_counts()
        v = self._sensors[self._adr_v]
        # one Observation, updated in place by step(): an allocation per physics step costs
        # more than the rest of the step's bookkeeping
        self._obs = Observation(v + self._next_noise(), v, self._sensors[self._adr_pos])
        return self._obs

    def step(self, u: float, delta_nm: float = 0.0) -> Observation:
        """Apply total force ``u`` (N) as N equal wheel torques for one physics step, and
        the heading loop's torque difference ``delta_nm`` (N m; + to the right wheels, - to
        the left ones).

        The two loops share each motor's limit: the heading loop's difference comes first (a
        robot pushed off its line on a side slope does not find it again by slowing down, one
        that slows does speed up again), and the speed share is clipped to the torque left,
        ``limit - |delta_nm|``; ``speed_clipped`` is then the sign of that clip (else 0), for
        the speed law's anti-windup.

        Raises
        ------
        PlantFault
            ``u`` is NaN/inf (it never reaches the motors), or the state went bad: a NaN or
            runaway speed, MuJoCo's bad ctrl/qacc/qvel/qpos warnings or the robot flipped
            (both read every ``_CHECK_EVERY`` steps, by :meth:`check_state`).  The message
            names step, time and cause.
        """
        tau = u * self._r_over_n
        if tau - tau != 0.0:  # NaN or +-inf (inf - inf is NaN): must never reach data.ctrl
            self._fault(f"input u = {u} is not finite (not applied to the motors)", before=True)
        if delta_nm != self._delta:  # the heading loop acts every few steps (NaN: always)
            self._set_difference(delta_nm)
        lim = self._lim
        if tau > lim:
            tau = lim
            self.speed_clipped = 1
        elif tau < -lim:
            tau = -lim
            self.speed_clipped = -1
        else:
            self.speed_clipped = 0
        if delta_nm:
            # per wheel through a memoryview: a third of the cost of two numpy calls
            right, left, c = tau + delta_nm, tau - delta_nm, self._ctrl_mv
            for i in self._right:
                c[i] = right
            for i in self._left:
                c[i] = left
            for i in self._centre:
                c[i] = tau
        else:
            self._ctrl.fill(tau)
        self._tau = tau
        # mj_step evaluates the sensors before it integrates: the reading is the state at
        # the start of this step, a one-sample measurement delay (as a digital controller
        # has), and row k of a trace is the state at t = k dt
        _mj_step(self.model, self.data)
        self.steps = k = self.steps + 1
        sensors = self._sensors
        v = sensors[self._adr_v]
        if not abs(v) < RUNAWAY_SPEED_MPS:  # also False for NaN
            self._runaway(v)
        if k == self._check_at:
            self._check_at = k + _CHECK_EVERY
            self.check_state()
        obs = self._obs
        obs.y_true = v
        obs.position_m = sensors[self._adr_pos]
        if self._noisy:
            i = self._noise_i
            if i == _NOISE_BLOCK:
                self._noise = self._rng.normal(0.0, self.velocity_noise_std, _NOISE_BLOCK)
                i = 0
            self._noise_i = i + 1
            v += self._noise.item(i)
        obs.y = v
        return obs

    def _set_difference(self, delta_nm: float) -> None:
        """Take the heading loop's new torque difference: the speed share's limit."""
        if delta_nm - delta_nm != 0.0:
            self._fault(f"torque difference {delta_nm} is not finite (not applied to the "
                        f"motors)", before=True)
        self._delta = delta_nm
        self._lim = self.torque_limit_nm - abs(delta_nm) if delta_nm else self.torque_limit_nm

    # -- cheap truth for the runner ------------------------------------------------------

    @property
    def torque_nm(self) -> float:
        """The speed loop's torque per wheel on the last step, after clipping, N m (the
        heading loop's difference comes on top, :attr:`wheel_torques_nm`)."""
        return self._tau

    @property
    def wheel_torques_nm(self) -> np.ndarray:
        """Each wheel's torque on the last step, N m (a live view: copy it to keep it)."""
        return self._ctrl

    @property
    def last_saturated(self) -> bool:
        """Whether some wheel's torque was at the motors' limit on the last step."""
        return float(np.max(np.abs(self._ctrl))) >= self.torque_limit_nm

    def heading_rad(self) -> float:
        """Yaw of the chassis x axis about the world z axis, rad (0 = along the path, +x)."""
        x = self._xmat
        b = self._rot_index
        return math.atan2(x[b + 3], x[b])

    def yaw_rate_rad_s(self) -> float:
        """Angular velocity of the chassis about the world z axis, rad/s (the heading's rate
        while pitch and roll hold)."""
        x = self._xmat
        b = self._rot_index
        w = self._qvel
        d = self._root_dof + 3  # a free joint's angular velocity is in the body frame
        return x[b + 6] * w[d] + x[b + 7] * w[d + 1] + x[b + 8] * w[d + 2]

    @property
    def time_s(self) -> float:
        """Simulated time, s."""
        return self.data.time

    def pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Chassis position (x, y, z) in m and orientation quaternion (w, x, y, z), copies."""
        p = self.pose_view
        return p[:3].copy(), p[3:].copy()

    def roll_pitch_rad(self) -> tuple[float, float]:
        """Chassis roll (left side up +) and pitch (nose up +) now, rad."""
        x = self._xmat
        b = self._rot_index
        # body x axis = column 0 of R: its z component R[2,0] is sin(pitch)
        return (math.atan2(x[b + 7], x[b + 8]), math.asin(max(-1.0, min(1.0, x[b + 6]))))

    def grade_under_robot(self) -> float:
        """Profile grade at the chassis x (the ground truth the controller does not see)."""
        return self.profile.grade_at(self._sensors[self._adr_pos])

    def pitch_error_rad(self) -> float:
        """Chassis pitch minus atan(grade under the robot), rad."""
        return self.roll_pitch_rad()[1] - math.atan(self.grade_under_robot())

    def lateral_m(self) -> float:
        """Chassis y (lateral drift from the start line), m."""
        return self._sensors[self._adr_pos + 1]

    def wheel_torque_nm(self, u) -> np.ndarray:
        """Per-wheel torque (N m) that total force(s) ``u`` (N) give, clipped as :meth:`step` does."""
        return np.clip(np.asarray(u, dtype=float) * self._r_over_n, -self.torque_limit_nm,
                       self.torque_limit_nm)

    def visual_bodies(self) -> list[tuple[int, str, list]] | None:
        """``(body id, link name, [VisualMesh])`` per link with visuals, the chassis first, for
        a URDF robot (its visual geometry, from yourdfpy's trimesh scene); None for an MJCF
        robot, whose visible geoms are in the model."""
        visuals = self.robot.visuals()
        if visuals is None:
            return None
        by_link: dict[str, list] = {}
        for v in visuals:
            by_link.setdefault(v.link, []).append(v)
        bodies = [(self.model.body(_PREFIX + link).id, link, meshes)
                  for link, meshes in by_link.items()]
        return sorted(bodies, key=lambda b: b[0])

    def wheel_speeds_rad_s(self) -> list[float]:
        """Wheel joint velocities in the order of ``wheel_names``, rad/s."""
        return [self._sensors[a] for a in self._adr_wheels]

    # -- model facts -----------------------------------------------------------------------

    def rolling_loss_n(self, speed_mps: float) -> float:
        """Longitudinal force the wheel damping costs at ``speed_mps`` (rolling without slip)."""
        r = self.wheel_radius_m
        return self.wheel_damping_nms * (speed_mps / r) / r

    def check_feasible(self, profile: GradeProfile | None = None,
                       speed_mps: float = NOMINAL_SPEED_MPS) -> None:
        """Raise ValueError if ``profile`` (default: this plant's) has a grade the motors
        cannot hold at ``speed_mps`` with the actual (payload-included) mass."""
        check_feasible(profile if profile is not None else self.profile, self.total_mass_kg,
                       self.u_max, self.rolling_loss_n(speed_mps), self.g,
                       friction=self.friction,
                       tip_cross_grade=self.half_track_m / max(self.com_height_m, 1e-9))

    # -- faults -----------------------------------------------------------------------------

    def _next_noise(self) -> float:
        if self.velocity_noise_std == 0.0:
            return 0.0
        return float(self._rng.normal(0.0, self.velocity_noise_std))

    def _warning_counts(self) -> tuple[int, ...]:
        return self._warn_pick(self._warn_mv)

    def _warning_cause(self) -> str:
        counts = self._warning_counts()
        causes = [text for (_, text), n, n0 in zip(_WARNINGS, counts, self._warn_counts)
                  if n > n0]
        self._warn_counts = counts
        return "; ".join(causes) or "the state became invalid"

    def check_state(self) -> None:
        """PlantFault if MuJoCo warned since the last check, a wheel (any robot geom that
        touches the ground) is past the ground's edge (a fault of its own, not a flip: the
        robot tips over there) or the robot has flipped.

        :meth:`step` calls it every ``_CHECK_EVERY`` steps; a run calls it once more at its
        end, so that no warning of its last steps goes unreported.
        """
        if self._warning_counts() != self._warn_counts:
            self._fault(self._warning_cause())
        # any ground-touching geom (a wheel) past the edge, checked before the tilt: off the
        # edge a robot tips over, and its chassis may still be over the ground when it does
        xp = self._geom_xpos
        far = [abs(xp[i]) for i in self._touching_y]
        top = max(far)
        # a NaN among them is an invalid state, not a robot off the edge: MuJoCo's warnings
        # and the speed check report it
        if top > self.half_width_m and not math.isnan(sum(far)):
            x, y = self.data.geom_xpos[self._touching[far.index(top)], :2]
            self._fault(f"left the terrain at x = {x:.2f} m, y = {y:.2f} m (the ground is "
                        f"{2.0 * self.half_width_m:g} m wide: terrain.width_m)")
        up_z = self._xmat[self._up_z_index]
        if up_z < FLIP_UP_Z:
            self._fault(f"robot flipped (chassis up-axis z = {up_z:.2f} < {FLIP_UP_Z})")

    def _runaway(self, v_mps: float) -> None:
        """The fault of a NaN or runaway forward speed ``v_mps`` after a step."""
        self._fault(f"forward speed is {v_mps:.4g} m/s; {self._warning_cause()}")

    def _fault(self, cause: str, before: bool = False) -> None:
        # time from the step count: the state (and data.time) may be invalid by now
        k = self.steps + (1 if before else 0)
        t = self.steps * self.dt_s
        raise PlantFault(f"rover: step {k}, t = {t:.3f} s: {cause}")
