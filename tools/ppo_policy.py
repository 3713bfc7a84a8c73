"""A PPO model saved by tools/train_ppo.py as a policy for tools/gym_compare.py.

    RCSMFLC_PPO_RUN=/work/ppo-runs/rover-rolling \\
        python tools/gym_compare.py --policy tools.ppo_policy:policy --scenario rover-rolling

Needs stable-baselines3 and torch (not dependencies of rcsmflc: train_ppo.py's docstring says
how they were installed).  The model acts once per ``control_period_s`` of its training (held
in between), and sees exactly the observation its training environment gave: gym_compare's
environment steps once per physics step, so the observation's ``error_rate_mps2`` (a filtered
backward difference per control period) is recomputed here at the training period from the
error it observes; every other element is the same at the same instant.
"""

from __future__ import annotations

import json
import os
import pickle
from pathlib import Path

import numpy as np

from rcsmflc.control.baselines import Differentiator
from rcsmflc.gym import OBSERVATION

#: where the run is read from when RCSMFLC_PPO_RUN is unset
DEFAULT_RUN = Path("/work/ppo-runs/rover-rolling")
_E, _DE = OBSERVATION.index("error_mps"), OBSERVATION.index("error_rate_mps2")


def to_force(a, lo_n: float, hi_n: float) -> float:
    """The model's action in [-1, 1] as the force (N) of the Box [lo_n, hi_n] (the map of
    gymnasium's RescaleAction, which train_ppo.py wraps the environment in)."""
    a = min(1.0, max(-1.0, float(np.asarray(a).reshape(-1)[0])))
    return lo_n + (a + 1.0) * 0.5 * (hi_n - lo_n)


def hide_indices(names) -> list[int]:
    """The observation's indices of the element ``names`` (``--hide``), each of OBSERVATION."""
    for n in names:
        if n not in OBSERVATION:
            raise SystemExit(f"--hide: expected one of {', '.join(OBSERVATION)}, got {n!r}")
    return [OBSERVATION.index(n) for n in names]


def hidden(obs: np.ndarray, idx: list[int]) -> np.ndarray:
    """``obs`` with the elements at ``idx`` set to 0 (what a model trained without them sees)."""
    if idx:
        obs = np.array(obs, dtype=np.float64)
        obs[idx] = 0.0
    return obs


class PPOPolicy:
    """The saved model (``model.zip``), its observation statistics (``vecnormalize.pkl``) and
    its control period (``meta.json``) of one run folder, acting deterministically."""

    def __init__(self, run_dir: str | Path | None = None) -> None:
        self.run_dir = Path(run_dir) if run_dir is not None else None
        self.model = None
        self._env = None
        self._episode = None

    def _load(self) -> None:
        try:
            import torch
            from stable_baselines3 import PPO
            from stable_baselines3.common.vec_env import VecNormalize
        except ImportError as exc:  # a tool's own venv (docs/gym.md), not the package's
            raise SystemExit(f"tools/ppo_policy.py: {exc.name or exc} is not installed; the PPO "
                             f"policy needs stable-baselines3 and torch (pip install "
                             f"stable-baselines3, docs/gym.md)") from None

        torch.set_num_threads(1)
        run = self.run_dir or Path(os.environ.get("RCSMFLC_PPO_RUN", DEFAULT_RUN))
        if not (run / "model.zip").is_file():
            raise SystemExit(f"RCSMFLC_PPO_RUN: no model.zip in {run} (train one with "
                             f"tools/train_ppo.py --out {run})")
        self.meta = json.loads((run / "meta.json").read_text())
        self.model = PPO.load(run / "model.zip", device="cpu")
        with open(run / "vecnormalize.pkl", "rb") as fh:
            self.norm = pickle.load(fh)  # VecNormalize.load without an environment to wrap
        if not isinstance(self.norm, VecNormalize):
            raise SystemExit(f"RCSMFLC_PPO_RUN: {run / 'vecnormalize.pkl'} is not a VecNormalize")
        self.norm.training = False
        self.hide = hide_indices(self.meta.get("hidden", []))
        self.run_dir = run

    def bind(self, env) -> PPOPolicy:
        """Act in ``env`` (rcsmflc/RoverSpeed-v0 with ``action="adaptive"``, whose physics step
        divides the model's control period)."""
        if self.model is None:
            self._load()
        inner = env.unwrapped
        period = self.meta["control_period_s"]
        self.every = round(period / inner.period_s)
        if self.every < 1 or abs(self.every * inner.period_s - period) > 1e-9:
            raise ValueError(f"env: its step ({inner.period_s:g} s) does not divide the model's "
                             f"control period ({period:g} s)")
        if inner.action_mode != "adaptive":
            raise ValueError("env: the model fills the adaptive term; use action='adaptive'")
        self.lo, self.hi = float(inner.action_space.low[0]), float(inner.action_space.high[0])
        self._env = inner
        self._episode = None
        return self

    def __call__(self, obs) -> np.ndarray:
        inner = self._env
        if self._episode != inner.episode_id:  # a new episode: the training env's reset
            self._episode = inner.episode_id
            self._de = Differentiator(self.every * inner.period_s,
                                      inner.episode.scn.hybrid.derivative_filter_s)
            self._k = 0
        if self._k % self.every == 0:
            o = np.array(obs, dtype=np.float64)
            o[_DE] = self._de(o[_E])
            o = hidden(o, self.hide)
            a, _ = self.model.predict(self.norm.normalize_obs(o[None, :]), deterministic=True)
            self._held = np.array((to_force(a, self.lo, self.hi),))
        self._k += 1
        return self._held


#: the policy gym_compare's ``--policy tools.ppo_policy:policy`` loads (RCSMFLC_PPO_RUN's run)
policy = PPOPolicy()
