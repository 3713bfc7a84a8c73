"""Each remedy of the robust RC-SMFLC switched off in turn: what it buys, measured.

    python tools/ablation.py [--seeds 3]

For every remedy of ``rcsmflc.rc_smflc.RCParams`` the law is run with that one remedy
disabled (all others at their defaults) on the built-in scenarios, and the worst figures are
printed as a Markdown table: the worst settling time over the grade phases (rover, with and
without velocity noise sigma = 0.02 m/s over ``--seeds`` seeds), the worst final |e| of the
welding phases relative to the scenario's span, and whether every run finished.
"""

from __future__ import annotations

import argparse
import sys

from rcsmflc import scenario as scenarios
from rcsmflc.plant import PlantFault
from rcsmflc.runner import run

#: remedy -> the override that disables it
ABLATIONS = {
    "none (defaults)": [],
    "event_period_s -> one sample": ["controller.event_period_s=0.002"],
    "noise_sigmas -> 0": ["controller.noise_sigmas=0"],
    "refractory_events -> 0": ["controller.refractory_events=0"],
    "re-expansion off": ["controller.expand_factor=1"],
    "bracket_margin -> 0": ["controller.bracket_margin=0"],
    "anti_windup off": ["controller.anti_windup=false"],
    "track_setpoint off": ["controller.track_setpoint=false"],
    "track_lead_events -> 0": ["controller.track_lead_events=0"],
}


def _worst_settle(summary: dict) -> float:
    worst = 0.0
    for p in summary["phases"][1:]:
        st = p["settling_time_s"]
        worst = max(worst, float("inf") if st is None else st)
    return worst


def _span(summary: dict, y0: float) -> float:
    """Set-point range of a welding run, from the plant's initial output."""
    ends = [y0] + [p[k] for p in summary["phases"] for k in ("setpoint_start", "setpoint_end")]
    return max(ends) - min(ends)


def row(sets: list[str], seeds: int) -> list[str]:
    out = []
    for name in ("rover-uphill", "rover-downhill"):
        for noise in (0.0, 0.02):
            worst = 0.0
            for seed in range(seeds if noise else 1):
                try:
                    s = run(scenarios.load(name, sets + [f"noise.velocity_std={noise}"], None,
                                           seed)).summary
                    worst = max(worst, _worst_settle(s))
                except PlantFault:
                    worst = float("inf")
            out.append("never" if worst == float("inf") else f"{worst:.1f}")
    for name in ("welding-step", "welding-ramp-up", "welding-ramp-down"):
        scn = scenarios.load(name, sets)
        s = run(scn).summary
        worst = max(p["final_abs_error"] for p in s["phases"])
        out.append(f"{100 * worst / _span(s, scn.welding.y0):.2f} %")
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    args = ap.parse_args(argv)
    cols = ["remedy disabled", "uphill settle s", f"uphill noisy settle s (worst of {args.seeds})",
            "downhill settle s", f"downhill noisy settle s (worst of {args.seeds})",
            "welding-step worst final |e| / span", "ramp-up", "ramp-down"]
    print("| " + " | ".join(cols) + " |\n|" + "---|" * len(cols))
    for label, sets in ABLATIONS.items():
        print("| " + " | ".join([label] + row(sets, args.seeds)) + " |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
