"""Throughput of a rover scenario against bare MuJoCo stepping of the same model.

    python tools/bench_rover.py [--scenario rover-uphill] [--repeats 3] [--json]

Measures, in one process and interleaved (``repeats`` rounds, median of each):

``scenario_steps_per_s``
    physics steps per wall second of the scenario's stepping loop (``rcsmflc.runner.run``,
    its ``wall_time_s``): physics, the hybrid law, the adaptive term, the plant's fault
    checks and the per-step bookkeeping.  Building the world before the loop and the
    metrics after it are setup and reporting, reported apart as ``setup_and_report_s``;
``bare_steps_per_s``
    steps per second of a Python loop of ``mujoco.mj_step`` on the same compiled model with
    a constant control, as many steps as the scenario took;
``ratio``
    the median over the rounds of each round's quotient (the two halves of a round run
    back to back, so a slow spell of the machine hits both); the target is >= 0.8
    (controller and bookkeeping <= 25 % of the physics).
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


def bare_steps_per_s(scn, steps: int, torque_nm: float) -> tuple[float, float]:
    """mj_step loop on the scenario's compiled model, constant wheel torque, ``steps`` steps.

    The torque is the scenario run's mean, so the bare robot drives over the same terrain
    with wheel contacts like the controlled one: a robot that left the ground would step
    cheaper and flatter the comparison.  Returns (steps/s, final chassis x in m).
    """
    plant = build_plant(scn)
    model, data = plant.model, plant.data
    plant.reset(scn.seed)
    data.ctrl[:] = torque_nm
    step = mujoco.mj_step
    t0 = time.perf_counter()
    for _ in range(steps):
        step(model, data)
    return steps / (time.perf_counter() - t0), float(plant.pose_view[0])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="rover-uphill")
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    scn = scenarios.load(args.scenario)
    scen, bare = [], []
    steps = 0
    outside = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        res = run(scn)
        wall = time.perf_counter() - t0
        steps = res.summary["steps"]
        scen.append(steps / res.summary["wall_time_s"])
        outside.append(wall - res.summary["wall_time_s"])
        rate, bare_x = bare_steps_per_s(scn, steps, float(res.trace.extra["torque_nm"].mean()))
        bare.append(rate)
    out = {
        "scenario": args.scenario,
        "steps": steps,
        "scenario_steps_per_s": statistics.median(scen),
        "bare_steps_per_s": statistics.median(bare),
        "ratio": statistics.median(a / b for a, b in zip(scen, bare)),
        "ratios": [a / b for a, b in zip(scen, bare)],
        "real_time_factor": statistics.median(scen) * res.summary["sim_time_s"] / steps,
        "setup_and_report_s": statistics.median(outside),
        "scenario_final_x_m": float(res.trace.extra["x_m"][-1]),
        "bare_final_x_m": bare_x,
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
