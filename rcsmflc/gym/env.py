"""``rcsmflc/RoverSpeed-v0``: a rover scenario's speed loop as a Gymnasium environment.

The hybrid PD + feedforward law of :mod:`rcsmflc.control.hybrid` stays in the loop and the
action is its adaptive term F_RC (N), the slot RC-SMFLC fills in ``rcsmflc run``
(``action="total"``: the whole longitudinal force instead).  One step is one control period:
the action is held over ``control_period_s`` (default: the physics step) while the PD and
the feedforward act at every physics step, as in the run.  The spaces, the reward and the
episode's end: docs/gym.md.
"""

from __future__ import annotations

import math
import os
import time
from bisect import bisect_right
from collections.abc import Mapping
from pathlib import Path

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..config import ConfigError
from ..control.base import Controller
from ..control.baselines import Differentiator
from ..control.hybrid import Hybrid
from ..plants.robot import RobotError
from ..runs import laws
from ..runs.rover_run import RoverLoop, build_heading, build_plant, segment_names
from ..runs.scenario import resolve_path, toml_literal
from ..runs.trace import STOPS
from .finish import finish

#: the observation's elements, in order (units in the names; docs/gym.md)
OBSERVATION = ("error_mps", "error_rate_mps2", "setpoint_mps", "setpoint_rate_mps2",
               "last_action_n", "imu_pitch_rad", "saturation")
ACTIONS = ("adaptive", "total")
_NDARRAY = np.ndarray
#: the grade is looked up only outside the stretch of constant grade the chassis was last in;
#: inside it by this margin, the lookup's own result is that stretch's grade exactly
_STRETCH_MARGIN_M = 1e-6
#: observations made at a time, as rows of one block (57 kB)
_OBS_BLOCK = 1024


class _Action(Controller):
    """The hybrid's adaptive slot filled by the environment's action (held, clipped, a NaN
    held as any controller's is)."""

    name = ""

    def reset(self) -> None:
        self._reset_common()
        self.value = 0.0

    def _update(self, y, y_d, yd_rate, saturation):
        return self.value

    def update(self, y: float, y_d: float, yd_rate: float = 0.0, saturation: int = 0) -> float:
        # the base class's, without its guards: the hybrid calls it with finite readings only
        # and the environment has checked the value against the action space (the limits)
        self.u = u = self.value
        return u


class _Total:
    """``action="total"``: the speed loop's output is the action itself (no PD, no
    feedforward), recorded as the run's adaptive share (``f_rc_n``)."""

    f_pd_n = 0.0

    def __init__(self) -> None:
        self.value = self.f_rc_n = 0.0
        self.saturation = 0

    def update(self, v: float, v_d: float, a_d: float) -> float:
        self.f_rc_n = f = self.value
        return f


class _Episode:
    """The state of one episode: plant, loops, what is recorded, where the set-point is."""

    def __init__(self, scn, plant, action: str, every: int, bodies: bool) -> None:
        self.scn, self.plant, self.every, self.bodies = scn, plant, every, bodies
        h = scn.hybrid
        self.slot = _Action(None, plant.dt_s, -plant.u_max, plant.u_max)
        self.hyb = Hybrid(self.slot, plant.nominal_mass_kg, plant.reflected_inertia_kg, h.kp, h.kd,
                          plant.dt_s, plant.u_min, plant.u_max, h.derivative_filter_s,
                          h.speed_filter_s)
        self.total = action == "total"
        self.heading, self.h_every = build_heading(scn, plant)
        self.visuals = None
        if bodies:
            try:
                self.visuals = plant.visual_bodies()
            except RobotError as exc:
                raise ConfigError(str(exc)) from None
        #: whose inspection attributes are recorded (a ControllerPolicy's law, if one acts)
        self.inspect = self.slot
        self.controller_name = "gym"
        #: the run's stepping loop (rcsmflc.runs.rover_run.RoverLoop), made at the first step:
        #: a ControllerPolicy binds its law after reset()
        self.loop = None
        self.done = False
        self.summary = None
        self.result = None

    @property
    def k(self) -> int:
        """Physics steps taken."""
        return 0 if self.loop is None else self.loop.k

    def start(self) -> RoverLoop:
        """The episode's stepping loop, from the plant's state at reset."""
        self.loop = RoverLoop(self.scn, self.plant, _Total() if self.total else self.hyb,
                              self.inspect, self.heading, self.h_every, self.y, self.x,
                              bodies=self.bodies)
        self.act = self.loop.hyb if self.total else self.slot
        self.wall0 = time.perf_counter()
        return self.loop


class RoverSpeedEnv(gym.Env):
    """A rover scenario's speed loop; see the module docstring and docs/gym.md.

    Parameters
    ----------
    scenario : str or Path
        A rover scenario: a built-in name (``rcsmflc list``) or a ``.toml`` file.
    robot : str or Path, optional
        Another robot (``.urdf``, ``.xacro``, ``.xml``), as ``--robot``.
    overrides : mapping or sequence of str
        Scenario fields by dotted key, as ``--set`` (``{"noise.velocity_std": 0.02}``).
    action : {"adaptive", "total"}
        The adaptive term F_RC of the hybrid law (N), or the whole force (N).
    control_period_s : float, optional
        How long one action is held, s: a whole number of physics steps (default one).
    action_cost : float
        c of the reward ``-|e| dt - c |dF| dt``, (m/s) per N (default 1e-3).
    render_mode : {None, "rerun", "rgb_array"}
        ``"rerun"``: each episode is written as a recording at its end (to ``rrd``);
        ``"rgb_array"``: :meth:`render` returns a frame (needs a GL backend for MuJoCo).
    rrd : str or Path, optional
        The recording of ``render_mode="rerun"`` (default ``recordings/<scenario>-gym.rrd``).
    """

    metadata = {"render_modes": ["rerun", "rgb_array"], "render_fps": 30}

    def __init__(self, scenario: str | Path = "rover-uphill", robot: str | Path | None = None,
                 overrides: Mapping | list | tuple | None = None, action: str = "adaptive",
                 control_period_s: float | None = None, action_cost: float = 1e-3,
                 render_mode: str | None = None, rrd: str | Path | None = None) -> None:
        if action not in ACTIONS:
            raise ConfigError(f"action: expected one of {', '.join(ACTIONS)}, got {action!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ConfigError(f"render_mode: expected None, 'rerun' or 'rgb_array', got "
                              f"{render_mode!r}")
        if isinstance(action_cost, bool) or not isinstance(action_cost, (int, float)) or not (
                math.isfinite(action_cost) and action_cost >= 0):
            raise ConfigError(f"action_cost: expected a finite number >= 0, got {action_cost!r}")
        if isinstance(overrides, Mapping):
            self._sets = [f"{k}={toml_literal(v)}" for k, v in overrides.items()]
        elif overrides is None or isinstance(overrides, (list, tuple)):
            self._sets = [str(s) for s in overrides or ()]
        else:
            raise ConfigError(f"overrides: expected a mapping or a list of 'key=value', got "
                              f"{type(overrides).__name__}")
        self._ref = str(scenario)
        # a name or a path taken from the working directory now, as --robot is (a later
        # chdir does not move it); a missing one is refused here, naming the folder
        self._robot = None if robot is None else str(resolve_path(
            str(robot), Path.cwd(), "on the command line", "rover.robot"))
        self.action_mode = action
        self.action_cost = float(action_cost)
        self.render_mode = render_mode
        scn = self.scenario()
        if scn.plant != "rover":
            raise ConfigError(f"scenario: {scn.name!r} is a {scn.plant} scenario; "
                              f"rcsmflc/RoverSpeed-v0 drives rover scenarios only")
        self._seed = scn.seed
        self._plant = build_plant(scn)
        self._plant_seed = scn.seed
        dt = self._plant.dt_s
        if control_period_s is None:
            self.every = 1
        else:
            every = round(control_period_s / dt) if isinstance(control_period_s, (int, float)) \
                and math.isfinite(control_period_s) else 0
            if every < 1 or abs(every * dt - control_period_s) > 1e-9 * max(1.0, every):
                raise ConfigError(f"control_period_s: expected a whole number (>= 1) of physics "
                                  f"steps of rover.timestep_s = {dt:g} s, got {control_period_s!r}")
            self.every = every
        self.period_s = self.every * dt
        p = self._plant
        lo, hi = (-p.u_max, p.u_max) if action == "adaptive" else (p.u_min, p.u_max)
        self.action_space = spaces.Box(lo, hi, shape=(1,), dtype=np.float64)
        self._lo, self._hi = float(lo), float(hi)
        inf = np.inf
        self.observation_space = spaces.Box(
            np.array([-inf, -inf, -inf, -inf, lo, -np.pi, -1.0]),
            np.array([inf, inf, inf, inf, hi, np.pi, 1.0]), dtype=np.float64)
        self._rrd = None
        if render_mode == "rerun":
            from ..views import targets

            self._rrd = targets.check_path(rrd if rrd is not None else
                                           targets.default_path(scn.name, "gym"))
        self._renderer = None
        if render_mode == "rgb_array":
            self._renderer = self._make_renderer(p.model)
        self.episode_id = 0
        self._ep = None
        #: the episode's generator's send (:meth:`_steps`); None before reset and after the end
        self._send = None

    # -- the scenario ---------------------------------------------------------------------
    def scenario(self, controller: str | None = None, seed: int | None = None):
        """The scenario as this environment runs it (``controller``: with that law as its
        adaptive term, for :class:`rcsmflc.gym.ControllerPolicy`)."""
        return laws.load(self._ref, self._sets, controller, seed, self._robot)

    @property
    def episode(self) -> _Episode:
        if self._ep is None:
            raise RuntimeError("call reset() before step()")
        return self._ep

    @staticmethod
    def _make_renderer(model):
        import mujoco

        try:
            return mujoco.Renderer(model, 240, 320)
        except Exception as exc:  # noqa: BLE001 - whatever the GL backend raises
            raise RuntimeError(
                f"render_mode='rgb_array' needs an OpenGL backend for MuJoCo and none works here "
                f"(MUJOCO_GL={os.environ.get('MUJOCO_GL', '')!r}: {exc}); set MUJOCO_GL=egl or "
                f"osmesa where one is installed, or use render_mode='rerun'") from None

    # -- Gymnasium API --------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start an episode; ``seed`` seeds the noise and the rolling terrain as ``--seed``
        does (None: the scenario's own seed first, then the last seed + 1)."""
        super().reset(seed=seed)
        if seed is not None:
            if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
                raise ConfigError(f"seed: expected an integer >= 0, got {seed!r}")
            self._seed = int(seed)
        elif self._ep is not None:
            self._seed += 1
        scn = self.scenario(seed=self._seed)
        if self._plant_seed != scn.seed:  # the terrain's roughness and profile are seeded
            self._plant = build_plant(scn)
            self._plant_seed = scn.seed
            if self._renderer is not None:
                self._renderer.close()
                self._renderer = self._make_renderer(self._plant.model)
        plant = self._plant
        ep = self._ep = _Episode(scn, plant, self.action_mode, self.every,
                                 self.render_mode == "rerun")
        self.episode_id += 1
        obs = plant.reset(scn.seed)
        ep.y, ep.x = obs.y, obs.position_m
        steps = self._steps(ep)
        out = next(steps)
        self._send = steps.send
        return out

    def _steps(self, ep: _Episode):
        """The episode as a generator: it yields the first observation and info, then is sent
        each step's checked action and yields the step's result, until the episode's end.

        One generator, not a method per step reading the episode's attributes: the names it
        needs are bound once, its state stays in its locals, and an environment step, one
        physics step by default, is otherwise about half bookkeeping."""
        plant, hyb, scn = ep.plant, ep.hyb, ep.scn
        total, every, period_s, cost = ep.total, self.every, self.period_s, self.action_cost
        dt = plant.dt_s
        v_target, ramp_s = scn.speed.target_mps, scn.speed.ramp_s
        a_ramp = v_target / ramp_s
        # the error's rate: Differentiator(period_s, hybrid.derivative_filter_s)'s two lines,
        # here on locals: its call per step cost a tenth of the environment's share of a step
        alpha = Differentiator(period_s, scn.hybrid.derivative_filter_s).alpha
        e_prev, rate = math.nan, 0.0
        # the IMU's pitch (nose up +) is asin of R[2,0] of its site's rotation matrix, which its
        # quaternion (w, x, y, z) gives as 2 (x z - w y): one read, where the quaternion's
        # unpacking and products cost a tenth of the environment's own share of a step
        imu_xmat, r20 = memoryview(plant.data.site_xmat.reshape(-1)), 9 * plant.imu_site_id + 6
        asin = math.asin
        # each observation is a fresh array, a row of a block made _OBS_BLOCK rows at a time
        # (its row views with it) and never written again once handed out: a user may keep
        # every one.  A numpy call per step (a copy of one buffer), after a physics step that
        # left the caches cold, was the largest single cost of the step after the physics
        n_obs = len(OBSERVATION)
        views, row, obs_mv = (), _OBS_BLOCK, None
        # phases by the foremost contact, as the run enters them
        blend = [float(b) - plant.front_contact_m for b in plant.profile.blend_starts_m]
        names, phase = segment_names(scn, plant), 0
        next_blend = blend[1] if len(blend) > 1 else math.inf
        # the true grade: the profile's lookup outside the constant stretch last found
        profile = plant.profile
        grade_at, grades = profile.grade_at, profile.grades.tolist()
        stretches = profile.constant_stretches_m(_STRETCH_MARGIN_M)
        los = [lo for lo, _ in stretches]
        g_lo, g_hi, g_in = math.inf, -math.inf, 0.0
        k, y, x, last, reward, loop, stop, end = 0, ep.y, ep.x, 0.0, 0.0, None, None, False
        while True:
            # the observation at step k; the set-point as the run's loop has it
            t = k * dt
            if t < ramp_s:
                a_d = a_ramp
                v_d = a_d * t
            else:
                v_d, a_d = v_target, 0.0
            e = y - v_d
            sat = plant.speed_clipped if total else hyb.saturation
            s_pitch = imu_xmat[r20]
            pitch = asin(-1.0 if s_pitch < -1.0 else 1.0 if s_pitch > 1.0 else s_pitch)
            if x >= next_blend:
                while phase + 1 < len(blend) and x >= blend[phase + 1]:
                    phase += 1
                next_blend = blend[phase + 1] if phase + 1 < len(blend) else math.inf
            if g_lo <= x <= g_hi:
                grade = g_in
            else:
                grade = grade_at(x)
                j = bisect_right(los, x) - 1
                if j >= 0 and x <= stretches[j][1]:
                    g_lo, g_hi, g_in = stretches[j][0], stretches[j][1], grades[j]
            if e_prev == e_prev:
                rate += alpha * ((e - e_prev) / period_s - rate)
            e_prev = e
            if row == _OBS_BLOCK:
                block = np.empty((_OBS_BLOCK, n_obs))
                views, obs_mv, row = list(block), memoryview(block.reshape(-1)), 0
            o = row * n_obs
            obs_mv[o], obs_mv[o + 1], obs_mv[o + 2], obs_mv[o + 3] = e, rate, v_d, a_d
            obs_mv[o + 4], obs_mv[o + 5], obs_mv[o + 6] = last, pitch, sat
            obs = views[row]
            row += 1
            info = {"grade": grade, "phase": names[phase], "t_s": t, "x_m": x}
            if loop is None:  # reset: the loop is made at the first step (a policy binds its
                f = yield obs, info  # law after reset)
                loop = ep.start()
                advance, rows, act, set_point = (loop.advance, loop.rec.rows, ep.act,
                                                 loop.set_point)
            elif stop is not None or end:
                break
            else:
                f = yield obs, reward, False, False, info
            act.value = f
            try:
                end = advance(every)
            except STOPS[1:] as exc:  # a plant fault (or a float error): the episode ends
                stop, end = exc, False
            # the period's |e| (true speed) from the rows the loop recorded; the first step's
            # set-point is the last observation's
            k1 = loop.k
            abs_e = 0.0
            if k1 > k:
                abs_e = abs(rows[k][1] - v_d)
                if k1 > k + 1:  # a period of several physics steps
                    for i in range(k + 1, k1):
                        abs_e += abs(rows[i][1] - set_point(i))
            k, y, x = k1, loop.y, loop.x
            reward = -abs_e * dt - cost * abs(f - last) * period_s
            last = f
        # the episode's end: its wall time from its first step to its last (a clock read per
        # step would cost a tenth of one here)
        loop.wall_s = time.perf_counter() - ep.wall0
        ep.done = True
        self._send = None
        ep.result = finish(ep, stop)
        info["summary"] = ep.summary = ep.result.summary
        if stop is not None:
            info["fault"] = str(stop)
        if self._rrd is not None:
            from ..views import recording

            recording.write([ep.result], self._rrd)
        terminated = stop is not None
        yield obs, reward, terminated, end and not terminated, info

    def _check_action(self, action) -> float:
        """The action as a float, or a ValueError naming it (NaN fails both bounds)."""
        try:
            a = np.asarray(action, dtype=np.float64)
        except (TypeError, ValueError):
            raise ValueError(f"action: expected an array of shape (1,) in "
                             f"{self.action_space}, got {action!r}") from None
        if a.size != 1 or a.ndim > 1:
            raise ValueError(f"action: expected shape (1,), got {a.shape}")
        f = a.item()
        box = self.action_space
        if not f >= box.low.item(0) or not f <= box.high.item(0):
            what = "NaN (never applied to the motors)" if f != f else f"{f!r} N"
            raise ValueError(f"action: {what} is outside the action space [{box.low.item(0):g}, "
                             f"{box.high.item(0):g}] N ({self.action_mode} force)")
        return f

    def step(self, action):
        send = self._send
        if send is None:
            raise RuntimeError("call reset() before step(): " + (
                "no episode yet" if self._ep is None else "the episode has ended"))
        # the common case, an array of shape (1,) within the Box, in scalar float math (ndim
        # and size: no tuple made, as for shape)
        if type(action) is _NDARRAY and action.ndim == 1 and action.size == 1:
            f = action.item()
            if not self._lo <= f <= self._hi:  # NaN and +-inf too
                f = self._check_action(action)
        else:
            f = self._check_action(action)
        return send(f)

    def render(self):
        """``"rgb_array"``: the scene now as an (H, W, 3) uint8 frame; ``"rerun"``: nothing
        (the recording is written at each episode's end)."""
        if self.render_mode != "rgb_array":
            return None
        self._renderer.update_scene(self.episode.plant.data)
        return self._renderer.render()

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
