"""Each remedy of the robust RC-SMFLC switched off in turn: what it buys, against issue 12's checks.

    python tools/ablation.py [--seeds 4] [--only NAME,...]

For every remedy of ``rcsmflc.control.rc_params.RCParams`` the law is run with that one remedy
disabled (all others at their defaults) and one Markdown row gives the worst figures of the
checks ``tools/against_pi.py`` reports, each against the tuned PI of the same scenario:

* rover-uphill / -downhill graded phases: worst IAE / PI, control TV / PI, settling - PI's (s);
* the same with speed noise sigma = 0.02 m/s over ``--seeds`` seeds: worst settling (s) and
  final |e| (m/s);
* rover-rolling seeds 0-4: worst RMS error after 5 s / PI;
* welding-step: IAE, settling (s); welding ramps: worst final |e| in % of the 80 K/s span, and
  whether each hold settles;
* the welding family of ``tools/against_pi.py`` (12 plants): how many do not converge.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import against_pi  # noqa: E402

from rcsmflc.runs import scenario as scenarios  # noqa: E402
from rcsmflc.runs.runner import run  # noqa: E402

#: remedy -> the override that disables it
ABLATIONS = {
    "none (defaults)": [],
    "event_period_s -> one sample": ["controller.event_period_s=0.002"],
    "lead_s -> 0, lag_lead off (sigma = e)": ["controller.lead_s=0", "controller.lag_lead=false"],
    "noise_sigmas -> 0": ["controller.noise_sigmas=0"],
    "expand_factor -> 1 (no search)": ["controller.expand_factor=1"],
    "landing -> 0 (no secant)": ["controller.landing=0"],
    "bracket_margin -> 0": ["controller.bracket_margin=0"],
    "lag_refractory off": ["controller.lag_refractory=false"],
    "lag_lead off": ["controller.lag_lead=false"],
    "stretch off (stretch_events -> 0)": ["controller.stretch_events=0"],
    "answer_stretch off": ["controller.answer_stretch=false"],
    "interpolate off": ["controller.interpolate=false"],
    "anti_windup off": ["controller.anti_windup=false"],
    "ramp_drift off": ["controller.ramp_drift=0"],
    "ramp_gain off (the per-event mean drift)": ["controller.ramp_gain=false"],
    "ramp_takeback off": ["controller.ramp_takeback=false"],
    "ramp_lag_id off": ["controller.ramp_lag_id=false"],
    "hold_lag_id off": ["controller.hold_lag_id=false"],
    "rate_span_frac -> 0": ["controller.rate_span_frac=0"],
    "ramp_first_frac -> 1": ["controller.ramp_first_frac=1"],
    "min_delta_frac -> 1e-4": ["controller.min_delta_frac=1e-4"],
}

COLUMNS = ("remedy disabled", "IAE/PI", "TV/PI", "settling - PI s", "noise settling s",
           "noise final m/s", "rolling RMS/PI", "welding-step IAE", "welding-step settling s",
           "ramps final % span", "holds settle", "family not converged")


def _summary(name: str, sets: list[str], controller: str, seed: int | None = None) -> dict | None:
    try:
        return run(scenarios.load(name, sets, controller, seed)).summary
    except Exception:  # noqa: BLE001 - a failed run is a row's finding, not the tool's crash
        return None


def _f(x: float, digits: int = 3) -> str:
    return "fail" if x is None or x != x else ("inf" if math.isinf(x) else f"{x:.{digits}g}")


def row(sets: list[str], seeds: int) -> list[str]:
    """The checks for the RC-SMFLC with ``sets`` (see the module docstring)."""
    iae = tv = dst = 0.0
    for name in ("rover-uphill", "rover-downhill"):
        a, b = _summary(name, sets, "rcsmflc"), _summary(name, [], "pid")
        if a is None:
            iae = tv = dst = math.inf
            continue
        for pa, pb in zip(a["phases"][1:], b["phases"][1:]):
            iae = max(iae, pa["iae"] / pb["iae"])
            tv = max(tv, pa["control_tv"] / pb["control_tv"])
            st = pa["settling_time_s"]
            dst = max(dst, math.inf if st is None else st - pb["settling_time_s"])
    n_st = n_fin = 0.0
    for name in ("rover-uphill", "rover-downhill"):
        for seed in range(seeds):
            a = _summary(name, sets + ["noise.velocity_std=0.02"], "rcsmflc", seed)
            for p in (a or {"phases": [{}, {"settling_time_s": None, "final_abs_error": math.inf}]}
                      )["phases"][1:]:
                st = p["settling_time_s"]
                n_st = max(n_st, math.inf if st is None else st)
                n_fin = max(n_fin, p["final_abs_error"])
    roll = 0.0
    for seed in range(5):
        a, b = _summary("rover-rolling", sets, "rcsmflc", seed), _summary("rover-rolling", [], "pid",
                                                                       seed)
        roll = max(roll, math.inf if a is None else a["rms_error_after_5s"] / b["rms_error_after_5s"])
    w = _summary("welding-step", sets, "rcsmflc")
    w_iae = math.inf if w is None else w["phases"][0]["iae"]
    w_st = None if w is None else w["phases"][0]["settling_time_s"]
    ramp, holds = 0.0, True
    for name in ("welding-ramp-up", "welding-ramp-down"):
        a = _summary(name, sets, "rcsmflc")
        if a is None:
            ramp, holds = math.inf, False
            continue
        for p in a["phases"]:
            ramp = max(ramp, 100.0 * p["final_abs_error"] / 80.0)
            holds = holds and not (p["name"] == "hold" and p["settling_time_s"] is None)
    fails = against_pi.failed_plants(against_pi.family_failures("rcsmflc", sets,
                                                                ("welding-step",)))
    return [_f(iae), _f(tv), _f(dst), _f(n_st), _f(n_fin), _f(roll), _f(w_iae), _f(w_st),
            _f(ramp), "yes" if holds else "**no**", f"{len(fails)}" + (f" ({', '.join(fails)})"
                                                                     if fails else "")]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=4)
    ap.add_argument("--only", default="", help="comma-separated remedy names (default: all)")
    a = ap.parse_args(argv)
    only = [s.strip() for s in a.only.split(",") if s.strip()]
    print("| " + " | ".join(COLUMNS) + " |")
    print("|---" * len(COLUMNS) + "|")
    for name, sets in ABLATIONS.items():
        if only and name not in only:
            continue
        print(f"| {name} | " + " | ".join(row(sets, a.seeds)) + " |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
