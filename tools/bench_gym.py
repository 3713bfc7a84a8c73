"""The cost of one rcsmflc/RoverSpeed-v0 step (through gym.make) against one step of
``rcsmflc run`` on the same scenario (issue 30's target: at most 1.3x).

    python tools/bench_gym.py [--scenario rover-uphill] [--repeats 3]

Two pairs, best of ``--repeats`` each: the zero action against a run with adaptive term
``none``, and ControllerPolicy("rcsmflc") against a run of ``rcsmflc`` (the law's own cost in
both).  A run's step is its summary's wall time over its steps (the loop alone); an env's
step is the wall time of ``env.step(policy(obs))`` in a plain Python loop, episode end
(the summary) included.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import rcsmflc  # noqa: E402
import rcsmflc.gym as rg  # noqa: E402


def env_us(env, policy) -> float:
    obs, _ = env.reset(seed=0)
    n = 0
    t0 = time.perf_counter()
    while True:
        obs, _, terminated, truncated, _ = env.step(policy(obs))
        n += 1
        if terminated or truncated:
            return (time.perf_counter() - t0) / n * 1e6


def run_us(scenario: str, controller: str) -> float:
    s = rcsmflc.run(scenario, controller=controller, seed=0).summary
    return s["wall_time_s"] / s["steps"] * 1e6


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="rover-uphill")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    env = gym.make(rg.ENV_ID, scenario=args.scenario)
    zero = np.zeros(1)
    print(f"{args.scenario}: us per physics step, best of {args.repeats}")
    for label, policy, ctl in (("zero action / none", lambda _o: zero, "none"),
                               ("ControllerPolicy('rcsmflc') / rcsmflc",
                                rg.ControllerPolicy("rcsmflc", env), "rcsmflc")):
        e = min(env_us(env, policy) for _ in range(args.repeats))
        r = min(run_us(args.scenario, ctl) for _ in range(args.repeats))
        print(f"  {label:40s} env {e:6.1f}  run {r:6.1f}  ratio {e / r:.2f}x (target <= 1.3x)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
