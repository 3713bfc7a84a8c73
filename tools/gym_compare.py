"""The zero action, RC-SMFLC, the tuned PI and a given policy on one rover scenario through
rcsmflc/RoverSpeed-v0, printed as ``rcsmflc compare`` prints (per phase settling, final |e|,
IAE, overshoot, TV), one table per seed and one of the means over the seeds.

    python tools/gym_compare.py --policy MODULE:CALLABLE --scenario rover-uphill --seeds 3

``MODULE:CALLABLE`` is a callable ``obs -> action`` (an array of shape (1,), the adaptive
force F_RC in N); if it has a ``bind(env)`` method (as ``rcsmflc.gym.ControllerPolicy``
does) it is called once with the environment.  E.g. ``--policy tools.gym_compare:hold_zero``.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from pathlib import Path
from types import SimpleNamespace

import gymnasium as gym
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import rcsmflc.gym as rg  # noqa: E402
from rcsmflc.cli import compare_data, format_compare  # noqa: E402


def hold_zero(_obs) -> np.ndarray:
    """The zero action: the hybrid's PD + feedforward alone."""
    return np.zeros(1)


def load_policy(spec: str):
    module, _, name = spec.partition(":")
    if not module or not name:
        raise SystemExit(f"--policy: expected MODULE:CALLABLE, got {spec!r}")
    obj = getattr(importlib.import_module(module), name, None)
    if not callable(obj):
        raise SystemExit(f"--policy: {spec} is not a callable")
    return obj


def episode(env, policy, seed: int) -> dict:
    if hasattr(policy, "bind"):
        policy.bind(env)
    obs, _ = env.reset(seed=seed)
    while True:
        obs, _, terminated, truncated, info = env.step(policy(obs))
        if terminated or truncated:
            return info["summary"]


def mean_summary(summaries: list[dict]) -> dict:
    """The per-phase and whole-run numbers averaged over seeds (a settling time only where every
    seed settles)."""
    out = {k: v for k, v in summaries[0].items() if k != "phases"}
    for k, v in out.items():
        if isinstance(v, float):
            out[k] = float(np.mean([s[k] for s in summaries]))
    out["converged"] = all(s["converged"] for s in summaries)
    out["stopped"] = next((s.get("stopped") for s in summaries if s.get("stopped")), None)
    phases = []
    for i, p in enumerate(summaries[0]["phases"]):
        q = dict(p)
        for k, v in p.items():
            vals = [s["phases"][i].get(k) if i < len(s["phases"]) else None for s in summaries]
            if isinstance(v, (int, float)) and not isinstance(v, bool):
                q[k] = None if None in vals else float(np.mean(vals))
            elif v is None and k == "settling_time_s":
                q[k] = None
        phases.append(q)
    out["phases"] = phases
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--policy", required=True, help="MODULE:CALLABLE, obs -> action")
    ap.add_argument("--scenario", default="rover-uphill")
    ap.add_argument("--seeds", type=int, default=1, help="seeds 0 .. N-1")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a scenario override, as rcsmflc's --set (repeatable)")
    args = ap.parse_args(argv)
    given = load_policy(args.policy)
    env = gym.make(rg.ENV_ID, scenario=args.scenario, overrides=args.set)
    scn = env.unwrapped.scenario()
    names = ["zero (PD + FF)", "rcsmflc", "pid (tuned PI)", args.policy]
    policies = [hold_zero, rg.ControllerPolicy("rcsmflc"), rg.ControllerPolicy("pid"), given]
    by_seed = []
    for seed in range(args.seeds):
        by_seed.append([episode(env, p, seed) for p in policies])
        res = [SimpleNamespace(summary=s) for s in by_seed[-1]]
        data = compare_data(scn, names, res, None)
        data["seed"] = seed  # the episode's, not the scenario file's
        print(format_compare(data))
        print()
    if args.seeds > 1:
        res = [SimpleNamespace(summary=mean_summary([row[j] for row in by_seed]))
               for j in range(len(names))]
        data = compare_data(scn, names, res, None)
        data["seed"] = f"0-{args.seeds - 1} (mean)"
        print(format_compare(data))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
