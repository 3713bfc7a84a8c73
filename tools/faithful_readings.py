"""The paper's own law, read fairly: each reading of Section 4 on the welding scenarios.

    python tools/faithful_readings.py            # the markdown table of docs/results.md

The paper leaves open how long an iteration lasts and where the operating points sit on the
n segments; ``rcsmflc-faithful`` takes both as parameters (``iteration_period_s``,
``operating_points``).  Each reading runs on welding-step, welding-ramp-up and
welding-ramp-down, beside the robust law and the tuned PI (the scenario's ``pid``):
the whole run's IAE, the settling time of the last phase from its start (the step, the hold
after a ramp; "-" = never) and its final |e| (mean over the last second).
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # run from a checkout too

from rcsmflc.runs import laws  # noqa: E402
from rcsmflc.runs.runner import run  # noqa: E402

SCENARIOS = ("welding-step", "welding-ramp-up", "welding-ramp-down")
#: (label, controller, --set overrides)
READINGS = (
    ("faithful, every sample an iteration, centres (default)", "rcsmflc-faithful", []),
    ("faithful, every sample, nodes", "rcsmflc-faithful",
     ["controller.operating_points=\"nodes\""]),
    ("faithful, u held 0.25 s per iteration, centres", "rcsmflc-faithful",
     ["controller.iteration_period_s=0.25"]),
    ("faithful, u held 0.25 s, nodes", "rcsmflc-faithful",
     ["controller.iteration_period_s=0.25", "controller.operating_points=\"nodes\""]),
    ("faithful, u held 0.5 s per iteration, centres", "rcsmflc-faithful",
     ["controller.iteration_period_s=0.5"]),
    ("faithful, u held 0.5 s, nodes", "rcsmflc-faithful",
     ["controller.iteration_period_s=0.5", "controller.operating_points=\"nodes\""]),
    ("faithful, u held 1 s per iteration, centres", "rcsmflc-faithful",
     ["controller.iteration_period_s=1.0"]),
    ("faithful, u held 1 s, nodes", "rcsmflc-faithful",
     ["controller.iteration_period_s=1.0", "controller.operating_points=\"nodes\""]),
    ("robust `rcsmflc`, defaults", "rcsmflc", []),
    ("tuned PI (least IAE on welding-step)", "pid", []),
)


def cell(summary: dict) -> str:
    last = summary["phases"][-1]
    iae = sum(p["iae"] for p in summary["phases"])
    settle = last["settling_time_s"]
    settle_txt = "-" if settle is None else f"{settle:.2f} s"
    return f"{iae:.3g} / {settle_txt} / {last['final_abs_error']:.2g}"


def main() -> int:
    print("| reading | " + " | ".join(SCENARIOS) + " |")
    print("|---|" + "---|" * len(SCENARIOS))
    for label, ctl, sets in READINGS:
        cells = [cell(run(laws.load(name, sets, ctl)).summary) for name in SCENARIOS]
        print(f"| {label} | " + " | ".join(cells) + " |")
    print("\nEach cell: IAE of the whole run (K) / settling of the last phase after its start "
          "(2 % band) / final |e| (K/s).")
    return 0


if __name__ == "__main__":
    sys.exit(main())
