"""Throughput of a rover scenario against bare MuJoCo stepping of the same model.

    python tools/bench_rover.py [--scenario rover-uphill] [--repeats 7] [--json]
                                [--kernel python|numba] [--check]

Measures, in one process, ``repeats`` rounds after one uncounted run (medians reported):

``scenario_steps_per_s``
    physics steps per wall second of the scenario's stepping loop (``rcsmflc.runs.runner.run``,
    its ``wall_time_s`` less the bare chunks run inside it): physics, the hybrid law, the
    adaptive term, the plant's fault checks and the per-step bookkeeping.  Building the
    world before the loop and the metrics after it are setup and reporting, reported apart
    as ``setup_and_report_s``;
``bare_steps_per_s``
    steps per second of a Python loop of ``mujoco.mj_step`` on its own copy of the same
    compiled model with a constant control, as many steps as the scenario took, run in
    chunks from the scenario's progress callback (once per simulated second), so the two
    halves interleave (see :class:`BareStepper`);
``ratio``
    the median over the rounds of each round's quotient; the goal is >= 0.85 (controller
    and bookkeeping <= 15 % of the physics, SPEC §5 and issue 26): ``--check`` exits 1 below it.

``bare_share_interleaved`` is the smallest share of a round's bare steps that ran inside the
scenario's loop (the rest run right after it).

Both stepping paths are measured in one run when numba is installed: the Python loop and the
compiled kernel (``RCSMFLC_KERNEL=numba``, :mod:`rcsmflc.runs.kernel`), their rounds
alternating; ``--kernel`` measures one.  ``--check`` holds the goal on the best path measured
and names it.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time

import os
from pathlib import Path

import mujoco

from rcsmflc.config import ConfigError
from rcsmflc.runs import kernel
from rcsmflc.runs import scenario as scenarios
from rcsmflc.runs.rover_run import build_plant
from rcsmflc.runs.runner import run


#: steps/s of the scenario against bare ``mj_step`` (SPEC §5: controller and bookkeeping at
#: most 15 % of the physics)
RATIO_GOAL = 0.85


class BareStepper:
    """The bare half: ``mj_step`` on its own copy of the scenario's compiled model, with a
    constant wheel torque, advanced in chunks and timed.

    The chunks run inside the scenario's progress callback, so the two halves interleave
    every few thousand steps and a slow spell of this (shared, virtual) machine hits both
    alike; run back to back they differed by up to 2x in either direction.  The torque is
    the scenario's mean, so the bare robot drives over the same terrain with wheel contacts
    like the controlled one: a robot that left the ground would step cheaper and flatter
    the comparison.
    """

    def __init__(self, scn, torque_nm: float) -> None:
        plant = build_plant(scn)
        self.plant, self.model, self.data = plant, plant.model, plant.data
        plant.reset(scn.seed)
        self.data.ctrl[:] = torque_nm
        self.steps = 0
        self.time_s = 0.0

    def run(self, steps: int) -> float:
        """Step ``steps`` times; returns the wall time it took, s."""
        model, data, step = self.model, self.data, mujoco.mj_step
        t0 = time.perf_counter()
        for _ in range(steps):
            step(model, data)
        dt = time.perf_counter() - t0
        self.steps += steps
        self.time_s += dt
        return dt


def one_round(scn, torque_nm: float, expected_steps: int, callbacks: int) -> dict:
    """One scenario run with the bare chunks interleaved; the scenario's loop time is its
    ``wall_time_s`` minus the time spent in the bare chunks."""
    bare = BareStepper(scn, torque_nm)
    chunk = max(1, expected_steps // max(1, callbacks))

    def progress(_fraction: float) -> None:
        bare.run(chunk)

    t0 = time.perf_counter()
    res = run(scn, progress)
    wall = time.perf_counter() - t0
    steps = res.summary["steps"]
    inside = bare.time_s
    if bare.steps < steps:  # the callbacks ran fewer chunks than the run had steps
        bare.run(steps - bare.steps)
    scenario_s = res.summary["wall_time_s"] - inside
    return {
        "steps": steps,
        "scenario_steps_per_s": steps / scenario_s,
        "bare_steps_per_s": bare.steps / bare.time_s,
        "setup_and_report_s": wall - res.summary["wall_time_s"],
        "torque_nm": float(res.trace.extra["torque_nm"].mean()),
        "sim_time_s": res.summary["sim_time_s"],
        "scenario_final_x_m": float(res.trace.extra["x_m"][-1]),
        "bare_final_x_m": float(bare.plant.pose_view[0]),
        "interleaved_share": inside / bare.time_s,
    }


def add_kernel_options(ap: argparse.ArgumentParser, check_help: str) -> None:
    """``--kernel`` and ``--check``, as every rover benchmark takes them (tools/bench_step.py
    too)."""
    ap.add_argument("--kernel", choices=kernel.MODES, default=None,
                    help="measure one stepping path (default: both where numba is installed)")
    ap.add_argument("--check", action="store_true", help=check_help)


def kernels(choice: str | None) -> list[str]:
    """The stepping paths to measure: ``choice``, else both where numba is installed (a
    missing numba for ``--kernel numba`` said in one line)."""
    if choice:
        try:
            use_kernel(choice)
        except ConfigError as exc:
            sys.exit(f"{Path(sys.argv[0]).name}: {exc}")
        return [choice]
    return list(kernel.MODES) if kernel.available() else ["python"]


def use_kernel(mode: str) -> None:
    """Select the rover loop's stepping path for the runs that follow (read at each run)."""
    os.environ[kernel.ENV] = mode
    kernel.mode()  # a missing numba said here, once, as the run would say it


def summary(scenario: str, rounds: list[dict], repeats: int) -> dict:
    """One path's figures from its rounds (medians)."""
    scen = [r["scenario_steps_per_s"] for r in rounds]
    bare = [r["bare_steps_per_s"] for r in rounds]
    ratios = [a / b for a, b in zip(scen, bare)]
    last = rounds[-1]
    return {
        "scenario": scenario,
        "steps": last["steps"],
        "scenario_steps_per_s": statistics.median(scen),
        "bare_steps_per_s": statistics.median(bare),
        "ratio": statistics.median(ratios),
        "ratios": ratios,
        "real_time_factor": statistics.median(scen) * last["sim_time_s"] / last["steps"],
        "setup_and_report_s": statistics.median(r["setup_and_report_s"] for r in rounds),
        "scenario_final_x_m": last["scenario_final_x_m"],
        "bare_final_x_m": last["bare_final_x_m"],
        "bare_share_interleaved": min(r["interleaved_share"] for r in rounds),
        "repeats": repeats,
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="rover-uphill")
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--json", action="store_true")
    add_kernel_options(ap, f"exit 1 when the best path's ratio is below {RATIO_GOAL} (a guard "
                           f"for the next change)")
    args = ap.parse_args(argv)
    scn = scenarios.load(args.scenario)
    modes = kernels(args.kernel)
    state = {}
    for mode in modes:
        use_kernel(mode)
        # a first run, not counted, gives the mean torque and the step count the rounds use
        # (and under the kernel, its compilation or cache load)
        calls = []
        first = run(scn, calls.append)
        state[mode] = (float(first.trace.extra["torque_nm"].mean()), first.summary["steps"],
                       len(calls))
    rounds = {m: [] for m in modes}
    for _ in range(args.repeats):
        for mode in modes:  # alternating: a slow spell of the machine hits both paths
            use_kernel(mode)
            torque, steps, callbacks = state[mode]
            r = one_round(scn, torque, steps, callbacks)
            state[mode] = (r["torque_nm"], r["steps"], callbacks)
            rounds[mode].append(r)
    outs = {m: summary(args.scenario, rounds[m], args.repeats) for m in modes}
    best = max(modes, key=lambda m: outs[m]["ratio"])
    if args.json:
        print(json.dumps({**outs[best], "kernel": best, "paths": outs}))
    else:
        for mode in modes:
            print(f"-- stepping path: {mode}")
            for k, v in outs[mode].items():
                print(f"{k:22s} {v:.4g}" if isinstance(v, float) else f"{k:22s} {v}")
        if len(modes) > 1:
            print(f"best path: {best} (ratio {outs[best]['ratio']:.3f}; "
                  + ", ".join(f"{m} {outs[m]['ratio']:.3f}" for m in modes) + ")")
    if args.check and outs[best]["ratio"] < RATIO_GOAL:
        print(f"bench_rover: ratio {outs[best]['ratio']:.3f} on the {best} path below the goal "
              f"{RATIO_GOAL}", file=sys.stderr)
        return 1
    if args.check:
        print(f"bench_rover: ratio {outs[best]['ratio']:.3f} on the {best} path meets the goal "
              f"{RATIO_GOAL}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
