"""Throughput of a rover scenario against bare MuJoCo stepping of the same model.

    python tools/bench_rover.py [--scenario rover-uphill] [--repeats 3] [--json]

Measures, in one process and interleaved (``repeats`` rounds, median of each):

``scenario_steps_per_s``
    physics steps per wall second of the whole scenario run (``rcsmflc.runner.run``):
    the hybrid law, the adaptive term, the plant's fault checks, the per-step bookkeeping
    and the metrics at the end;
``bare_steps_per_s``
    steps per second of a Python loop of ``mujoco.mj_step`` on the same compiled model with
    a constant control, as many steps as the scenario took;
``ratio``
    their quotient; the target is >= 0.8 (controller and bookkeeping <= 25 % of physics).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time

import mujoco

from rcsmflc import scenario as scenarios
from rcsmflc.rover_run import build_plant
from rcsmflc.runner import run


def bare_steps_per_s(scn, steps: int) -> float:
    """mj_step loop on the scenario's compiled model, constant control, ``steps`` steps."""
    plant = build_plant(scn)
    model, data = plant.model, plant.data
    plant.reset(scn.seed)
    data.ctrl[:] = 0.5 * plant.torque_limit_nm
    step = mujoco.mj_step
    t0 = time.perf_counter()
    for _ in range(steps):
        step(model, data)
    return steps / (time.perf_counter() - t0)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="rover-uphill")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    scn = scenarios.load(args.scenario)
    scen, bare = [], []
    steps = 0
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        res = run(scn)
        wall = time.perf_counter() - t0
        steps = res.summary["steps"]
        scen.append(steps / wall)
        bare.append(bare_steps_per_s(scn, steps))
    out = {
        "scenario": args.scenario,
        "steps": steps,
        "scenario_steps_per_s": statistics.median(scen),
        "bare_steps_per_s": statistics.median(bare),
        "ratio": statistics.median(scen) / statistics.median(bare),
        "real_time_factor": statistics.median(scen) * res.summary["sim_time_s"] / steps,
        "repeats": args.repeats,
    }
    if args.json:
        print(json.dumps(out))
    else:
        for k, v in out.items():
            print(f"{k:22s} {v:.4g}" if isinstance(v, float) else f"{k:22s} {v}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
