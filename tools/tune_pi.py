"""The welding PI baseline: the (kp, ki) with the least IAE on the nominal step, re-runnable.

    python tools/tune_pi.py [--scenario welding-step] [--json]

A deterministic search over the PI gains (kd = 0) of ``[controller.pid]``, each candidate
judged by a full run of the scenario through :func:`rcsmflc.runs.runner.run` (so the IAE is the
metric of :mod:`rcsmflc.runs.metrics`, the plant and its saturation the real ones):

1. a coarse grid, :data:`GRID_POINTS` x :data:`GRID_POINTS` gains spaced evenly in log10 over
   :data:`KP_RANGE` x :data:`KI_RANGE`;
2. from the grid's best, a pattern search in log10(kp), log10(ki): try the eight moves
   of the current step (axes and diagonals), take the best that lowers the IAE, halve the
   step when none does, stop when the step is below :data:`FINAL_STEP_DEC` decades.

The result is rounded to :data:`SIG_DIGITS` significant digits (the gains a scenario file
holds). It prints the gains, their IAE, settling time, control TV and overshoot, and the
command that reproduces the run. The whole search on welding-step is 223 runs of 15 s of
plant time, about 1 s on one core.
"""

from __future__ import annotations

import argparse
import json
import math
import sys

import numpy as np

from rcsmflc.runs import scenario as scenarios
from rcsmflc.runs.runner import run

#: coarse grid bounds (plant-input units per output unit, and per unit·s) and size
KP_RANGE = (1e-3, 1.0)
KI_RANGE = (1e-3, 10.0)
GRID_POINTS = 13
#: pattern search: first step, and the step below which it stops (decades of log10 gain)
FIRST_STEP_DEC = 0.125
FINAL_STEP_DEC = 0.002
SIG_DIGITS = 3
MOVES = [(a, b) for a in (-1, 0, 1) for b in (-1, 0, 1) if (a, b) != (0, 0)]


def pi_sets(kp: float, ki: float) -> list[str]:
    """The ``--set`` overrides that make a scenario's PI the manual PI (kp, ki), kd = 0."""
    return [f"controller.pid.kp={float(kp)!r}", f"controller.pid.ki={float(ki)!r}",
            "controller.pid.kd=0", "controller.pid.tuning=manual"]


def phase_metrics(kp: float, ki: float, scenario: str = "welding-step") -> dict:
    """The first phase's metrics of ``scenario`` run with the PI (kp, ki), kd = 0."""
    scn = scenarios.load(scenario, pi_sets(kp, ki), controller="pid")
    return run(scn).summary["phases"][0]


def iae(kp: float, ki: float, scenario: str = "welding-step") -> float:
    """IAE of the first phase of ``scenario`` with the PI (kp, ki) (output units x s)."""
    return phase_metrics(kp, ki, scenario)["iae"]


def round_sig(x: float, digits: int = SIG_DIGITS) -> float:
    """``x`` rounded to ``digits`` significant digits."""
    return float(f"{x:.{digits - 1}e}")


def search(scenario: str = "welding-step") -> tuple[float, float, float]:
    """The least-IAE (kp, ki) of ``scenario`` and that IAE, by the grid then the pattern
    search of the module docstring, the gains rounded to :data:`SIG_DIGITS` digits."""
    cache: dict[tuple[float, float], float] = {}

    def cost(lkp: float, lki: float) -> float:
        key = (round(lkp, 9), round(lki, 9))
        if key not in cache:
            cache[key] = iae(10.0 ** lkp, 10.0 ** lki, scenario)
        return cache[key]

    grid_kp = np.linspace(*np.log10(KP_RANGE), GRID_POINTS)
    grid_ki = np.linspace(*np.log10(KI_RANGE), GRID_POINTS)
    best = min(((float(a), float(b)) for a in grid_kp for b in grid_ki),
               key=lambda g: cost(*g))
    step = FIRST_STEP_DEC
    while step >= FINAL_STEP_DEC:
        here = cost(*best)
        tries = [(best[0] + a * step, best[1] + b * step) for a, b in MOVES]
        cand = min(tries, key=lambda g: cost(*g))
        if cost(*cand) < here:
            best = cand
        else:
            step /= 2.0
    kp, ki = round_sig(10.0 ** best[0]), round_sig(10.0 ** best[1])
    return kp, ki, iae(kp, ki, scenario)


def neighbours_beating(kp: float, ki: float, frac: float = 0.1,
                       scenario: str = "welding-step") -> list[tuple[float, float, float]]:
    """The gains among the eight neighbours ``(kp (1 +- frac), ki (1 +- frac))`` (and the
    axis ones) whose IAE is lower than that of (kp, ki): empty at a least-IAE point."""
    own = iae(kp, ki, scenario)
    out = []
    for a, b in MOVES:
        n_kp, n_ki = kp * (1.0 + a * frac), ki * (1.0 + b * frac)
        v = iae(n_kp, n_ki, scenario)
        if v < own:
            out.append((n_kp, n_ki, v))
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="welding-step")
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    args = ap.parse_args(argv)
    kp, ki, _ = search(args.scenario)
    m = phase_metrics(kp, ki, args.scenario)
    cmd = (f"rcsmflc run {args.scenario} --controller pid --set controller.pid.kp={kp:g} "
           f"--set controller.pid.ki={ki:g} --json --no-rrd")
    out = {"scenario": args.scenario, "kp": kp, "ki": ki, "iae": m["iae"],
           "settling_time_s": m["settling_time_s"], "control_tv": m["control_tv"],
           "overshoot": m["overshoot"], "final_abs_error": m["final_abs_error"], "command": cmd}
    if args.json:
        print(json.dumps(out))
    else:
        st = m["settling_time_s"]
        print(f"least-IAE PI on {args.scenario}: kp = {kp:g}, ki = {ki:g}")
        print(f"  IAE {m['iae']:.4g}, settling {'never' if st is None else f'{st:.3g} s'}, "
              f"control TV {m['control_tv']:.4g}, overshoot {m['overshoot']:.4g}, "
              f"final |e| {m['final_abs_error']:.3g}")
        print(f"  {cmd}")
    return 0 if math.isfinite(m["iae"]) else 1


if __name__ == "__main__":
    sys.exit(main())
