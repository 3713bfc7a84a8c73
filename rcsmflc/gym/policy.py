"""Our controllers as policies of ``rcsmflc/RoverSpeed-v0``.

:class:`ControllerPolicy` holds one registered controller built as ``rcsmflc run`` builds
the hybrid's adaptive term (the scenario's parameters for it, a ``pid``'s critical-damping
tuning) and acts from the observation only: the measured speed is ``error + set-point``,
the anti-windup flag is the observation's ``saturation``.
"""

from __future__ import annotations

import numpy as np

from ..control import base as controllers
from ..runs.rover_run import build_hybrid
from .env import OBSERVATION, RoverSpeedEnv

_E, _VD, _SAT = (OBSERVATION.index(n) for n in ("error_mps", "setpoint_mps", "saturation"))
_empty = np.empty
#: actions made at a time, as rows of one block
_BLOCK = 1024


class ControllerPolicy:
    """A registered controller (``"rcsmflc"``, ``"pid"``, ``"none"``, ...) as a policy.

    ``policy = ControllerPolicy("rcsmflc", env)``; then ``action = policy(obs)`` at every
    step.  Bound to an environment (here or by :meth:`bind`), it builds a fresh controller
    for each of its episodes, with the episode's scenario, seed and force limits, and the
    episode's ``info["summary"]`` names it and holds its events and crossings, as the run's.
    """

    def __init__(self, name: str = "rcsmflc", env=None) -> None:
        controllers.get(name)  # ConfigError naming the allowed names
        self.name = name
        self._env = None
        self._episode = None
        self.ctl = None
        self._row, self._actions, self._action_mv = _BLOCK, (), None
        if env is not None:
            self.bind(env)

    def bind(self, env) -> ControllerPolicy:
        """Act in ``env`` (a ``gym.make`` result or a :class:`RoverSpeedEnv`)."""
        inner = getattr(env, "unwrapped", env)
        if not isinstance(inner, RoverSpeedEnv):
            raise TypeError(f"env: expected rcsmflc/RoverSpeed-v0, got {type(inner).__name__}")
        if inner.action_mode != "adaptive":
            raise ValueError("env: a ControllerPolicy fills the adaptive term; make the "
                             "environment with action='adaptive'")
        self._env = inner
        self._episode = None
        return self

    def _build(self) -> None:
        env = self._env
        if env is None:
            raise RuntimeError("ControllerPolicy: bind(env) first (or give env=)")
        ep = env.episode
        scn = env.scenario(self.name, ep.scn.seed)
        self.ctl = build_hybrid(scn, ep.plant).adaptive
        ep.inspect = self.ctl
        ep.controller_name = self.name
        self._update = self.ctl.update
        self._episode = env.episode_id

    def __call__(self, obs) -> np.ndarray:
        env = self._env
        if env is None or self._episode != env.episode_id:
            self._build()
        # read through a memoryview, as Python floats: numpy scalars would make every
        # operation of the law several times dearer, and its state numpy scalars from then on
        o = memoryview(obs)
        v_d = o[_VD]
        u = self._update(o[_E] + v_d, v_d, 0.0, int(o[_SAT]))
        # a fresh array, a row of a block made _BLOCK at a time, as the environment makes its
        # observations: no numpy call per action
        i = self._row
        if i == _BLOCK:
            block = _empty((_BLOCK, 1))
            self._actions, self._action_mv, i = list(block), memoryview(block.reshape(-1)), 0
        self._action_mv[i] = u
        self._row = i + 1
        return self._actions[i]
