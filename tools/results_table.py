"""Run every controller on every built-in scenario and print a Markdown table per scenario.

    python tools/results_table.py [--scenarios a,b] [--controllers x,y] [--set KEY=VALUE ...]

Each row is one controller; per phase it shows the settling time (s, "-" = never inside the
band at the end), the final |e|, the max |e| and the control total variation per second over
the phase's last 5 s; a rover row adds the RMS error after 5 s, the largest roll, lateral drift
and heading error over the run.  A run that fails (plant fault) is shown with its message.  The
figures are those of ``rcsmflc run SCENARIO --controller NAME --json``; nothing is tuned
per row.
"""

from __future__ import annotations

import argparse
import sys

from rcsmflc.config import ConfigError
from rcsmflc.control import base as controllers
from rcsmflc.plants.base import PlantFault
from rcsmflc.runs import scenario as scenarios
from rcsmflc.runs.runner import run

# The rover's adaptive term: the laws the rover issue compares (the rest need f_hat/b_hat of
# a second-order plant, or repeated trials, and are welding baselines).
ROVER_CONTROLLERS = ("rcsmflc", "rcsmflc-faithful", "pid", "smc-bl", "none")


def _fmt(x, digits=3):
    return "-" if x is None else f"{x:.{digits}g}"


def table(name: str, names: list[str], overrides: list[str]) -> str:
    lines = []
    header = None
    for ctl in names:
        try:
            res = run(scenarios.load(name, overrides, ctl))
        except (PlantFault, FloatingPointError) as exc:
            lines.append(f"| {ctl} | run failed: {exc} |")
            continue
        s = res.summary
        if header is None:
            cols = ["controller"]
            for p in s["phases"]:
                cols += [f"{p['name']} settle s", "final abs e", "max abs e", "TV/s last 5 s"]
            if s["plant"] == "rover":
                cols += ["RMS e after 5 s", "max roll rad", "drift m", "heading rad"]
            header = "| " + " | ".join(cols) + " |\n|" + "---|" * len(cols)
        row = [ctl]
        for p in s["phases"]:
            row += [_fmt(p["settling_time_s"]), _fmt(p["final_abs_error"]),
                    _fmt(p["max_abs_error"]), _fmt(p["control_tv_per_s_last5"])]
        if s["plant"] == "rover":
            row += [_fmt(s["rms_error_after_5s"]), _fmt(s["max_abs_roll_rad"]),
                    _fmt(s["lateral_drift_m"]), _fmt(s["max_abs_heading_error_rad"])]
        lines.append("| " + " | ".join(row) + " |")
    return f"### {name}\n\n{header or ''}\n" + "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenarios", default=",".join(scenarios.builtin()))
    ap.add_argument("--controllers", default="")
    ap.add_argument("--set", dest="overrides", action="append", default=[])
    args = ap.parse_args(argv)
    try:
        for name in args.scenarios.split(","):
            plant = scenarios.load_raw(name)[0].get("plant", "welding")
            if args.controllers:
                names = args.controllers.split(",")
            elif plant == "rover":
                names = list(ROVER_CONTROLLERS)
            else:
                # the rule base drives with a file extracted from a run: its table is
                # tools/rulebase_results.py
                names = [n for n in controllers.names() if n != "rulebase"]
            print(table(name, names, args.overrides))
    except ConfigError as exc:
        print(f"results_table: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
