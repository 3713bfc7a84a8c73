"""Running a rover scenario: terrain from the profile, the MuJoCo rover, the hybrid law.

Phases are entered by position: a phase is a terrain segment, from the step the chassis
reaches where the segment's grade starts to blend in
(:func:`rcsmflc.runs.metrics.terrain_phase_starts`).  The desired speed ramps from 0 to
``speed.target_mps`` over ``speed.ramp_s``; the run ends when the chassis passes the end of
the profile.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

from ..config import ConfigError, build
from ..control import base as controllers
from ..control.base import Controller
from ..control.heading import HeadingLoop
from ..control.hybrid import Hybrid
from ..plants.robot import RobotError, check_target_speed, load_robot
from ..plants.rover import RoverPlant, heading_from_quat, roll_pitch_from_quat
from ..plants.terrain import GradeProfile, rolling_profile
from ..resources import ROOT
from . import kernel as kernel_mod
from . import laws
from .metrics import PhaseSpan, rms, terrain_phase_starts
from .scenario import Scenario
from .stops import time_limit_note
from .trace import STOPS, Recorder, RunResult, no_gc, stop_message, summarize

#: poses for the 3-D view and the attitude metrics are sampled at this rate, Hz
POSE_RATE_HZ = 60.0
#: the progress callback is called once per this many pose samples (a simulated second)
PROGRESS_EVERY_POSES = 60


class _Samples:
    """Fixed-shape samples copied into one preallocated array, doubled when full.

    One array copy per sample and no object per sample: for a run's 3400 pose samples of
    every body 2.5 ms, against 8 ms for a list of copies made into an array at the end.
    """

    def __init__(self, shape: tuple[int, ...], capacity: int) -> None:
        self._a = np.empty((max(capacity, 1), *shape))
        self.n = 0

    def add(self, value) -> None:
        if self.n == len(self._a):
            self._a = np.concatenate([self._a, np.empty_like(self._a)])
        self._a[self.n] = value
        self.n += 1

    def array(self) -> np.ndarray:
        """The samples so far (a view: the run hands it over and adds no more)."""
        return self._a[:self.n]


def build_profile(scn: Scenario):
    """The scenario's grade profile (segments, or a seeded rolling profile)."""
    t = scn.terrain
    try:
        if t.rolling:
            return rolling_profile(scn.seed, t.rolling_length_m, t.rolling_max_grade,
                                   max_cross_grade=t.rolling_max_cross_grade)
        return GradeProfile([(s.length_m, s.grade, s.cross_grade) for s in t.segments],
                            t.transition_m)
    except ValueError as exc:
        raise ConfigError(str(exc)) from None


def build_plant(scn: Scenario) -> RoverPlant:
    """The scenario's robot on its terrain (ConfigError for an impossible setup or a bad
    robot file: a URDF is parsed and checked before anything is built)."""
    r = scn.rover
    path = ROOT / r.robot if not r.robot.startswith("/") else Path(r.robot)
    packages = [p if p.startswith("/") else str(ROOT / p) for p in r.package_paths]
    try:
        robot = load_robot(path, r.wheel_radius_m, r.wheels, wheel_effort_nm=r.wheel_effort_nm,
                           package_paths=packages, gazebo_friction=r.gazebo_friction,
                           xacro_args=r.xacro_args, missing_meshes=r.missing_meshes)
        check_target_speed(robot, scn.speed.target_mps)
        return RoverPlant(build_profile(scn), scn.terrain.kind, scn.seed, r.timestep_s,
                          r.payload_kg, scn.noise.velocity_std, robot,
                          roughness_m=scn.terrain.roughness_m, width_m=scn.terrain.width_m)
    except ValueError as exc:
        raise ConfigError(str(exc)) from None


def _adaptive_term(name: str, raw: dict, where: str, inertia: float, kp: float, kd: float,
                   dt_s: float, limit: float) -> Controller:
    """A hybrid loop's adaptive term, starting at 0 (the PD and the feedforward carry the
    loop's output, the adaptive term only the unknown remainder).

    A ``pid`` with ``tuning = "critical-damping"`` gets the gains of
    :meth:`rcsmflc.control.baselines.PIDParams.critically_damped` for the loop's nominal
    ``inertia`` (without any payload: it is unknown to every law) and PD gains; the
    resolved gains are the controller's ``p``.
    """
    cls = controllers.get(name)
    params = build(cls.Params, raw, where)
    if getattr(params, "tuning", "manual") == "critical-damping":
        given = sorted({"kp", "ki", "kd"} & set(raw))
        if given:
            raise ConfigError(
                f"{where}.{given[0]} is set by {where}.tuning = 'critical-damping' "
                f"(ki = inertia Kp^2 / (4 (1 + Kd)), kp = kd = 0); to give gains by hand set "
                f"{where}.tuning = 'manual'")
        params = params.critically_damped(inertia, kp, kd)
    return cls(params, dt_s, -limit, limit, u_initial=0.0)


def build_hybrid(scn: Scenario, plant: RoverPlant) -> Hybrid:
    """The speed loop: the hybrid law with the scenario's adaptive term (``none`` = PD +
    feedforward only), its inertia m_eff = mass + reflected inertia of the robot model."""
    name = scn.controller_name
    h = scn.hybrid
    m_eff = plant.nominal_mass_kg + plant.reflected_inertia_kg
    adaptive = _adaptive_term(name, laws.params_of(scn), laws.where(name), m_eff,
                              h.kp, h.kd, plant.dt_s, plant.u_max)
    return Hybrid(adaptive, plant.nominal_mass_kg, plant.reflected_inertia_kg, h.kp, h.kd,
                  plant.dt_s, plant.u_min, plant.u_max, h.derivative_filter_s, h.speed_filter_s)


def build_heading(scn: Scenario, plant: RoverPlant) -> tuple[HeadingLoop | None, int]:
    """The heading loop (:mod:`rcsmflc.control.heading`) and its sample period in physics steps;
    ``(None, 1)`` for ``heading.controller = "none"``."""
    hp = laws.heading_loop(scn)
    if hp.controller == "none":
        return None, 1
    if not plant.steerable:
        raise ConfigError(
            f"heading.controller = {hp.controller!r} needs driven wheels on both sides of the "
            f"robot, and {scn.rover.robot} has them on one side only (wheels "
            f"{', '.join(plant.wheel_names)}); set heading.controller = 'none'")
    every = max(1, round(hp.sample_period_s / plant.dt_s))
    dt_s = every * plant.dt_s
    limit = hp.max_torque_frac * plant.torque_limit_nm
    n = len(plant.wheel_names)
    yaw_j = plant.yaw_inertia_kgm2 * plant.wheel_radius_m / (n * plant.half_track_m)
    adaptive = _adaptive_term(hp.controller, laws.heading_params(scn),
                              laws.where(hp.controller, "heading"), yaw_j, hp.kp, 0.0,
                              dt_s, limit)
    return HeadingLoop(hp, adaptive, yaw_j, limit, dt_s), every


def segment_names(scn: Scenario, plant: RoverPlant) -> list[str]:
    """Each terrain segment's phase name: its own, else ``segment-<i>``."""
    given = [s.name for s in scn.terrain.segments] if not scn.terrain.rolling else []
    return [given[i] if i < len(given) and given[i] else f"segment-{i}"
            for i in range(len(plant.profile.segments))]


def terrain_phases(scn: Scenario, plant: RoverPlant, x) -> list[tuple[str, int, int, float]]:
    """The run's phases ``(name, first, stop, grade)`` over the samples at positions ``x``:
    a phase starts when the robot meets its segment's blend with its foremost contact, ahead
    of the chassis origin."""
    starts = terrain_phase_starts(x + plant.front_contact_m, plant.profile.blend_starts_m)
    names, n = segment_names(scn, plant), len(x)
    phases = []
    for i, a_idx in enumerate(starts):
        b_idx = starts[i + 1] if i + 1 < len(starts) else n
        if b_idx > a_idx:
            phases.append((names[i], a_idx, b_idx, plant.profile.segments[i][1]))
    return phases


def finish(scn: Scenario, plant: RoverPlant, hyb: Hybrid, ctl: Controller, rec: Recorder,
           pose_k: list[int], pose_p: _Samples, body_p: _Samples | None,
           body_q: _Samples | None, heading: HeadingLoop | None, h_rec: Recorder | None,
           h_every: int, wall_s: float, stop: BaseException | None, visuals=None,
           law_params: dict | None = None) -> RunResult:
    """A rover run's samples made into its :class:`RunResult`: the arrays derived from time,
    the terrain phases, the summary (what ``--json`` prints).  Shared by :func:`run_rover` and
    the Gymnasium environment (:mod:`rcsmflc.gym`), whose episode is a run stepped from
    outside; ``ctl`` is the law whose inspection ``rec`` recorded, ``law_params`` its raw
    parameters (default: the scenario's), ``stop`` what ended the run early, if anything
    did."""
    profile = plant.profile
    dt = plant.dt_s
    x_end = float(profile.total_length_m)
    v_target, ramp_s = scn.speed.target_mps, scn.speed.ramp_s
    a_ramp = v_target / ramp_s
    cols = rec.columns_as_arrays()
    grade_at = profile.grade_at
    x = cols["x_m"]
    u = cols["u"]
    # Derived once here rather than appended per step: the set-point and the feedforward are
    # functions of time, saturation is the hybrid's clip at the force limits.
    t_s = np.arange(len(x)) * dt
    v_d = np.where(t_s < ramp_s, a_ramp * t_s, v_target)
    a_d = np.where(t_s < ramp_s, a_ramp, 0.0)
    poses = pose_p.array()
    roll, pitch = roll_pitch_from_quat(poses[:, 3:])
    grade_pose = np.asarray(grade_at(poses[:, 0]))
    extra = {
        "x_m": x,
        "grade": np.asarray(grade_at(x)),
        "cross_grade": np.asarray(profile.cross_grade_at(x)),
        "f_ff_n": hyb.m_eff_kg * a_d,
        "saturated": np.abs(u) >= plant.u_max,
        "pose_step": np.asarray(pose_k, dtype=np.int64), "pose": poses,
    }
    if body_p is not None:
        extra["body_pos"] = body_p.array()
        extra["body_quat"] = body_q.array()
    extra["torque_nm"] = plant.wheel_torque_nm(u)
    phases = terrain_phases(scn, plant, x)
    n = len(x)
    yaw_pose = heading_from_quat(poses[:, 3:])
    # the straight line the heading loop holds, drawn 1 cm above the ground
    line_x = np.linspace(0.0, x_end, max(2, int(x_end) + 1))
    extra["line_xyz"] = np.column_stack([line_x, np.zeros_like(line_x),
                                         profile.height_at(line_x) + 0.01])
    extra["heading_pose_rad"] = yaw_pose
    if h_rec is not None:
        extra["heading"] = _heading_trace(h_rec, n, phases, dt * h_every)
    trace = rec.trace([(nm, a, b) for nm, a, b, _ in phases], dt, v_d, extra, cols)
    band = scn.metrics.band_abs if scn.metrics.band_abs is not None else (
        scn.metrics.band_rel * v_target)
    spans = [PhaseSpan(nm, a, b, band, {"grade": g}) for nm, a, b, g in phases]
    e = trace.y_true - trace.y_d
    after5 = trace.t_s >= 5.0
    summary = summarize(
        scn, ctl, trace, spans, dt, wall_s, discrete=False, plant_name="rover",
        max_abs_roll_rad=float(np.max(np.abs(roll))) if len(roll) else 0.0,
        max_abs_pitch_error_rad=float(np.max(np.abs(pitch - np.arctan(grade_pose))))
        if len(pitch) else 0.0,
        lateral_drift_m=float(np.max(np.abs(poses[:, 1]))) if len(poses) else 0.0,
        rms_error_after_5s=rms(e[after5]),
        saturated_fraction=float(np.mean(extra["saturated"])) if n else 0.0,
        mass_kg=plant.nominal_mass_kg, reflected_inertia_kg=plant.reflected_inertia_kg,
        payload_kg=plant.payload_kg, distance_m=float(x[-1]) if n else 0.0,
        robot=scn.rover.robot, wheels=plant.wheel_names, wheel_radius_m=plant.wheel_radius_m,
        front_contact_m=plant.front_contact_m,
        **_resolved_gains(ctl, laws.params_of(scn) if law_params is None else law_params),
    )
    summary["held_nonfinite_measurements"] += hyb.held_nonfinite
    summary["converged"] = bool(summary["converged"] and n and x[-1] >= x_end)
    summary["max_abs_heading_error_rad"] = float(np.max(np.abs(yaw_pose))) if len(yaw_pose) \
        else 0.0
    summary["heading"] = {"controller": laws.heading_loop(scn).controller,
                          **({} if heading is None else {
                              "yaw_inertia_nm_s2": heading.rate.m_eff_kg,
                              "max_torque_nm": heading.rate.u_max,
                              "sample_period_s": dt * h_every,
                              **_resolved_gains(heading.adaptive, laws.heading_params(scn))})}
    pose_k = np.asarray(pose_k, dtype=np.int64)
    for ph, (_, a_idx, b_idx, _) in zip(summary["phases"], phases):
        sel = (pose_k >= a_idx) & (pose_k < b_idx)
        ph["max_abs_heading_error_rad"] = float(np.max(np.abs(yaw_pose[sel]))) if sel.any() \
            else None
        ph["lateral_drift_m"] = float(np.max(np.abs(poses[sel, 1]))) if sel.any() else None
    if stop is None and not (n and x[-1] >= x_end):
        # the time limit came first: not a fault (exit 0), but said in the table, the JSON
        # and the recording's events/stopped
        summary["converged"] = False
        note = time_limit_note(summary["sim_time_s"], bool(scn.rover.max_duration_s))
        summary["stopped"] = f"time limit at {x[-1] if n else 0.0:.1f} m of {x_end:.1f} m ({note})"
    if stop is not None:
        summary["converged"] = False
        summary["stopped"] = stop_message(stop)
        return RunResult(summary, trace, scn, summary["stopped"], model=plant.model,
                         interrupted=isinstance(stop, KeyboardInterrupt), visuals=visuals)
    return RunResult(summary, trace, scn, model=plant.model, visuals=visuals)


def _heading_trace(h_rec: Recorder, n: int, phases, dt_s: float):
    """The heading loop's trace at its own samples (those of the first ``n`` physics
    steps), its phases at the same physics steps as the speed loop's."""
    cols = h_rec.columns_as_arrays()
    keep = cols["step"] < n
    cols = {k: v[keep] for k, v in cols.items()}
    steps = cols["step"]
    h_phases = [(nm, int(np.searchsorted(steps, a)), int(np.searchsorted(steps, b)))
                for nm, a, b, _ in phases]
    return h_rec.trace(h_phases, dt_s, cols["r_d"], {"step": steps.astype(np.int64)}, cols)


def _resolved_gains(ctl, raw: dict) -> dict:
    """The gains a ``pid`` adaptive term used (``raw``: its parameters as given), for the
    JSON (a tuning rule's result is seen nowhere else): ``{"pid": {"tuning", "kp", "ki",
    "kd"}}``, or nothing for other laws."""
    if ctl.name != "pid":
        return {}
    p = ctl.p
    return {"pid": {"tuning": raw.get("tuning", "manual"), "kp": p.kp, "ki": p.ki, "kd": p.kd}}


class RoverLoop:
    """The rover's stepping loop, stepped from outside: :func:`run_rover` drives it to the end
    in one :attr:`advance`, the Gymnasium environment (:mod:`rcsmflc.gym`) one control period
    per step.  One physics step: the set-point, the speed law, the heading loop at its rate,
    the plant, the trace's row (and the law's inspection when it acted), a pose at the pose
    rate.

    Parameters
    ----------
    scn, plant
        The scenario and its plant, reset (``y``, ``x_m``: its first measurement).
    hyb
        The speed loop: a :class:`~rcsmflc.control.hybrid.Hybrid`, or anything with its
        ``update(v, v_d, a_d)``, ``f_pd_n``, ``f_rc_n`` and ``saturation`` (the environment's
        whole-force action).
    inspect : Controller
        The law whose inspection attributes the trace records (the hybrid's adaptive term).
    heading, h_every
        The heading loop and its period in physics steps (:func:`build_heading`).
    bodies : bool
        Every body's pose at the pose rate too (``body_p``, ``body_q``).
    progress : callable, optional
        Called with the share of the profile driven, once a simulated second.
    kernel : bool
        Hand the steps to the compiled kernel (:mod:`rcsmflc.runs.kernel`, numba) where it
        replicates the loop's laws (:func:`rcsmflc.runs.kernel.eligible`; else the Python loop
        takes every step); the results are identical.

    Attributes
    ----------
    advance : callable
        ``advance(steps) -> bool``: take up to ``steps`` physics steps; True once the run has
        ended (the chassis past the profile's end, or the time limit).  A plant fault (or
        Ctrl-C) propagates and ends the loop, its state kept as of the last whole step.
    kernel : RoverKernel or None
        The compiled kernel in use (its ``counts()``: why it returned to Python, how often).
    k, y, x
        After an :attr:`advance`: the number of steps taken, the last measurement (speed,
        position); ``rec`` / ``h_rec`` hold the speed loop's and the heading loop's samples.
    """

    def __init__(self, scn: Scenario, plant: RoverPlant, hyb, inspect: Controller,
                 heading: HeadingLoop | None, h_every: int, y: float, x_m: float, *,
                 bodies: bool = False, progress=None, kernel: bool = False) -> None:
        self.plant, self.hyb, self.heading, self.h_every = plant, hyb, heading, h_every
        self.bodies = bodies
        dt = self.dt_s = plant.dt_s
        self.x_end = float(plant.profile.total_length_m)
        self.v_target, self.ramp_s = scn.speed.target_mps, scn.speed.ramp_s
        self.a_ramp = self.v_target / self.ramp_s
        self.max_steps = int(math.ceil(scn.rover_time_limit_s(self.x_end) / dt))
        self.pose_every = max(1, round(1.0 / (POSE_RATE_HZ * dt)))
        self.inspect = inspect
        self.rec = Recorder(inspect, ("f_pd_n", "f_rc_n", "x_m"))
        # the heading loop's samples: (r, r, D) as a law's (y, y_true, u), then its own columns
        self.h_rec = None if heading is None else Recorder(
            heading.adaptive, ("r_d", "d_pd_nm", "d_rc_nm", "lateral_m", "heading_rad", "step"))
        self.pose_k: list[int] = []
        cap = min(self.max_steps // self.pose_every + 1, 1 << 16)
        nb = plant.model.nbody
        self.pose_p = _Samples((7,), cap)
        self.body_p = _Samples((nb, 3), cap if bodies else 1)
        self.body_q = _Samples((nb, 4), cap if bodies else 1)
        self.k = 0
        self.y, self.x = y, x_m
        self.wall_s = 0.0
        self.kernel = None
        if kernel and kernel_mod.eligible(hyb, heading):
            self.kernel = kernel_mod.RoverKernel(
                self, PROGRESS_EVERY_POSES if progress is not None else 0)
        # the generator's send, not a method calling it: the environment advances once a
        # physics step, and a call layer and the loop's state saved and restored per call
        # would be a tenth of its step
        steps = self._loop(inspect, progress)
        next(steps)
        self.advance = steps.send

    @classmethod
    def build(cls, scn: Scenario, *, bodies: bool = False, progress=None,
              kernel: bool = False) -> RoverLoop:
        """The scenario's loop as ``rcsmflc run`` steps it: its plant (reset to the scenario's
        seed), the hybrid speed law with the scenario's adaptive term, the heading loop."""
        plant = build_plant(scn)
        hyb = build_hybrid(scn, plant)
        heading, h_every = build_heading(scn, plant)
        obs = plant.reset(scn.seed)
        return cls(scn, plant, hyb, hyb.adaptive, heading, h_every, obs.y, obs.position_m,
                   bodies=bodies, progress=progress, kernel=kernel)

    def set_point(self, k: int) -> float:
        """The desired speed at step ``k``, m/s (computed as the loop does)."""
        t = k * self.dt_s
        return self.a_ramp * t if t < self.ramp_s else self.v_target

    def _loop(self, ctl: Controller, progress):
        """The stepping loop as a generator over bound names (it runs once per physics step):
        sent a number of steps, it takes them and yields whether the run has ended; its state
        stays in its own locals from one advance to the next."""
        plant, hyb, heading, h_every, bodies = (self.plant, self.hyb, self.heading,
                                                self.h_every, self.bodies)
        dt, ramp_s, a_ramp, v_target = self.dt_s, self.ramp_s, self.a_ramp, self.v_target
        x_end, max_steps, pose_every = self.x_end, self.max_steps, self.pose_every
        rec, h_rec, pose_k = self.rec, self.h_rec, self.pose_k
        add, snap = rec.rows.append, rec.snap
        update, step, pose_view = hyb.update, plant.step, plant.pose_view
        add_k, add_pose = pose_k.append, self.pose_p.add
        add_body_p, add_body_q = self.body_p.add, self.body_q.add
        xpos, xquat = plant.data.xpos, plant.data.xquat
        if heading is not None:
            h_ctl, rate, h_add, h_snap, h_rows = (heading.adaptive, heading.rate,
                                                  h_rec.rows.append, h_rec.snap, h_rec.rows)
            h_update, lateral, yaw, yaw_rate = (heading.update, plant.lateral_m,
                                                plant.heading_rad, plant.yaw_rate_rad_s)
        k, y, x = self.k, self.y, self.x
        # the next steps at which the heading loop acts (-1: never) and a pose is sampled: one
        # comparison per step each, no modulo
        delta, h_next, pose_next = 0.0, 0 if heading is not None else -1, 0
        last_events, h_last = rec.last_events, h_rec.last_events if h_rec is not None else 0
        kern = self.kernel
        end = False
        try:
            while True:
                stop = k + (yield end)
                if stop > max_steps:
                    stop = max_steps
                while k < stop and x < x_end:
                    if kern is not None:
                        # the kernel's steps; the loop below takes the next one itself
                        (ok, k, y, x, delta, h_next, pose_next, last_events,
                         h_last) = kern(k, stop, y, x, delta, h_next, pose_next, last_events,
                                        h_last)
                        if not ok:
                            kern.fault()
                        if k >= stop or x >= x_end:
                            break
                    t = k * dt
                    if t < ramp_s:
                        u = update(y, a_ramp * t, a_ramp)
                    else:
                        u = update(y, v_target, 0.0)
                    if k == h_next:
                        h_next += h_every
                        lat, psi, r = lateral(), yaw(), yaw_rate()
                        delta = h_update(lat, psi, r, y)
                        h_add((r, r, delta, heading.r_d, rate.f_pd_n, rate.f_rc_n, lat, psi, k))
                        if h_ctl.events != h_last:
                            h_last = h_snap(len(h_rows) - 1)
                    obs = step(u, delta)
                    if plant.speed_clipped:  # the heading loop's share left the speed loop less
                        hyb.saturation = plant.speed_clipped
                    y, x = obs.y, obs.position_m
                    add((y, obs.y_true, u, hyb.f_pd_n, hyb.f_rc_n, x))
                    if ctl.events != last_events:
                        last_events = snap(k)
                    if k == pose_next:
                        pose_next += pose_every
                        add_k(k)
                        add_pose(pose_view)
                        if bodies:  # only at the pose rate: the per-step path stays lean
                            add_body_p(xpos)
                            add_body_q(xquat)
                        if progress is not None and len(pose_k) % PROGRESS_EVERY_POSES == 0:
                            progress(x / x_end)
                    k += 1
                self.k, self.y, self.x = k, y, x
                end = k >= max_steps or x >= x_end
                if end:
                    # the plant reads MuJoCo's warnings and the tilt every few steps: the
                    # last ones too
                    plant.check_state()
        finally:  # a fault, or Ctrl-C, mid-advance
            self.k, self.y, self.x = k, y, x

    def trim(self) -> None:
        """After a stop mid-step: the pose samples kept are those of steps in the trace."""
        n = len(self.rec.rows)
        pose_k = self.pose_k
        while pose_k and pose_k[-1] >= n:
            pose_k.pop()
        # a Ctrl-C can land between the appends of one sample
        samples = (self.pose_p, self.body_p, self.body_q) if self.bodies else (self.pose_p,)
        m = min(len(pose_k), *(s.n for s in samples))
        del pose_k[m:]
        for s in samples:
            s.n = min(s.n, m)

    def finish(self, scn: Scenario, hyb: Hybrid, stop: BaseException | None, visuals=None,
               law_params: dict | None = None) -> RunResult:
        """The run's :class:`RunResult` (:func:`finish`); ``hyb`` is the speed loop's hybrid
        law (its inertia and held samples are reported)."""
        return finish(scn, self.plant, hyb, self.inspect, self.rec, self.pose_k, self.pose_p,
                      self.body_p if self.bodies else None,
                      self.body_q if self.bodies else None, self.heading, self.h_rec,
                      self.h_every, self.wall_s, stop, visuals, law_params)


def run_rover(scn: Scenario, progress=None, *, partial: bool = False,
              bodies: bool = False) -> RunResult:
    """Run a rover scenario once; see :func:`rcsmflc.runs.runner.run`.

    With ``bodies`` the trace's extra also holds ``body_pos`` [F, nbody, 3] and
    ``body_quat`` [F, nbody, 4] (w, x, y, z): every body's world pose at the ``pose_step``
    samples, for the recording's 3-D view; and a URDF robot's visual meshes are loaded into
    the result's ``visuals``.
    """
    loop = RoverLoop.build(scn, bodies=bodies, progress=progress,
                           kernel=kernel_mod.mode() == "numba")
    visuals = None
    if bodies:
        try:  # loaded now: a URDF's broken visual mesh is bad input, found before the run
            visuals = loop.plant.visual_bodies()
        except RobotError as exc:
            raise ConfigError(str(exc)) from None
    stop = None
    wall0 = time.perf_counter()
    with no_gc():
        try:
            loop.advance(loop.max_steps)
        except STOPS as exc:
            if not partial:
                raise
            stop = exc
            loop.trim()
    loop.wall_s = time.perf_counter() - wall0
    return loop.finish(scn, loop.hyb, stop, visuals)
