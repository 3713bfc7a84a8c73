"""The cost of one rcsmflc/RoverSpeed-v0 step (through gym.make) against one step of
``rcsmflc run`` on the same scenario (issue 30's target: at most 1.3x).

    python tools/bench_gym.py [--scenario rover-uphill] [--repeats 10] [--wrappers] [--check]

Two pairs.  The environment's step, which the goal is on: the zero action against a run with
adaptive term ``none`` (the same physics, PD and feedforward on both sides; the environment's
interface is the difference).  And, for the record, ControllerPolicy("rcsmflc") against a run
of ``rcsmflc`` (the law's own cost in both): its env side is the environment's step plus the
policy's own call (reading the observation, its law called from outside the loop, a fresh
action array), which is the policy's cost, not the environment's.  An env's step is
``env.step(policy(obs))`` in a plain Python loop; a run's step is that of
:class:`rcsmflc.runs.rover_run.RoverLoop`, the loop ``rcsmflc run`` drives (with cyclic GC
off, as ``run_rover`` has it; the env's loop runs with it on, as a user's does: its
collections cost about 0.1 us a step).

Both episodes are cut into chunks of ``--chunk`` physics steps, timed each (process time:
the time this process ran, not the time other jobs took from it), the last chunk (the env's
holds the episode's end, its summary) left out; over the
``--repeats`` rounds (env and run alternating) each chunk's fastest time is kept and the
sums compared: a chunk covers the same stretch of the same episode in both, and a slow spell
of this shared machine (other jobs on its two cores) only lengthens the chunks it hits,
which another round then runs faster.  ``--check`` exits 1 when the environment's step (the
zero action's pair) is above 1.3x.

The environment is what ``gym.make`` gives: the registration leaves out Gymnasium's
OrderEnforcing and PassiveEnvChecker wrappers (the environment enforces reset-before-step
and checks its actions itself; a test runs ``check_env`` on it), so it is the bare
:class:`~rcsmflc.gym.RoverSpeedEnv`.  ``--wrappers`` measures it inside both wrappers, as
Gymnasium's default registration would make it.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import rcsmflc.gym as rg  # noqa: E402
from rcsmflc.runs import laws  # noqa: E402
from rcsmflc.runs.rover_run import RoverLoop  # noqa: E402
from rcsmflc.runs.trace import no_gc  # noqa: E402

#: issue 30: an env step costs at most this many run steps
RATIO_GOAL = 1.3


def env_chunks(env, policy, chunk: int) -> list[float]:
    """One episode's wall time per ``chunk`` env steps (the last chunk may be shorter)."""
    obs, _ = env.reset(seed=0)
    out = []
    clock = time.process_time
    done = False
    while not done:
        t0 = clock()
        for _ in range(chunk):
            obs, _, terminated, truncated, _ = env.step(policy(obs))
            if terminated or truncated:
                done = True
                break
        out.append(clock() - t0)
    return out


def run_chunks(scenario: str, controller: str, chunk: int) -> tuple[list[float], int]:
    """The run's loop on the same episode, timed per ``chunk`` steps; and its steps."""
    scn = laws.load(scenario, [], controller, 0)
    loop = RoverLoop.build(scn)
    out = []
    clock = time.process_time
    with no_gc():
        end = False
        while not end:
            t0 = clock()
            end = loop.advance(chunk)
            out.append(clock() - t0)
    return out, loop.k


def compare(env, policy, scenario: str, controller: str, repeats: int, chunk: int) -> dict:
    """us per step of env and run (sum of each chunk's fastest), and their ratio."""
    env_best = run_best = None
    for _ in range(repeats):
        e = np.asarray(env_chunks(env, policy, chunk))
        r, steps = run_chunks(scenario, controller, chunk)
        r = np.asarray(r)
        if len(e) != len(r):
            raise SystemExit(f"the env's episode ({len(e)} chunks) is not the run's ({len(r)})")
        env_best = e if env_best is None else np.minimum(env_best, e)
        run_best = r if run_best is None else np.minimum(run_best, r)
    # the last chunk left out of both: the env's holds the episode's end (the summary)
    counted = (len(env_best) - 1) * chunk
    e_us, r_us = env_best[:-1].sum() / counted * 1e6, run_best[:-1].sum() / counted * 1e6
    return {"env_us": e_us, "run_us": r_us, "ratio": e_us / r_us, "steps": steps}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="rover-uphill")
    ap.add_argument("--repeats", type=int, default=10,
                    help="rounds, env and run alternating; each chunk's best is kept")
    ap.add_argument("--chunk", type=int, default=500, help="physics steps per timed chunk")
    ap.add_argument("--wrappers", action="store_true",
                    help="the env inside Gymnasium's OrderEnforcing and PassiveEnvChecker")
    ap.add_argument("--check", action="store_true",
                    help=f"exit 1 when the environment's step is above {RATIO_GOAL}x")
    args = ap.parse_args(argv)
    spec = gym.spec(rg.ENV_ID)
    if args.wrappers:
        spec = dataclasses.replace(spec, order_enforce=True, disable_env_checker=False)
    env = gym.make(spec, scenario=args.scenario)
    zero = np.zeros(1)
    print(f"{args.scenario}: {env}, us per physics step, each {args.chunk}-step chunk's best "
          f"of {args.repeats}")
    env_ratio = None
    for label, policy, ctl in (("env step: zero action / none", lambda _o: zero, "none"),
                               ("+ ControllerPolicy('rcsmflc') / rcsmflc",
                                rg.ControllerPolicy("rcsmflc", env), "rcsmflc")):
        c = compare(env, policy, args.scenario, ctl, args.repeats, args.chunk)
        goal = f"(goal <= {RATIO_GOAL}x)" if env_ratio is None else "(the policy's call included)"
        env_ratio = c["ratio"] if env_ratio is None else env_ratio
        print(f"  {label:40s} env {c['env_us']:6.2f}  run {c['run_us']:6.2f}  ratio "
              f"{c['ratio']:.3f}x {goal}", flush=True)
    if args.check and env_ratio > RATIO_GOAL:
        print(f"bench_gym: the environment's step is {env_ratio:.3f}x a run's, above the goal "
              f"{RATIO_GOAL}x", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
