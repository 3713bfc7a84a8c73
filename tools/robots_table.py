"""The shipped robots on the paper's grade cases: the two tables of docs/robots.md.

    python tools/robots_table.py --table ours       # rover.xml, rover.urdf, diffbot at 4.2 m/s
    python tools/robots_table.py --table examples   # the published robots' examples, each at its speed

Each row is ``rcsmflc run SCENARIO --robot ROBOT --set ... --json`` under the robust RC-SMFLC
with its defaults and the default heading loop (full-length scenarios; the burger_like on
10/20/20 m segments, its 0.2 m/s needing more than the step cap over 230 m).  Per phase:
settling time to ±0.05 m/s from the phase's start (s; "-" = never), final |e| (mean over the
phase's last second, m/s), max |e| (m/s); ``examples`` adds the largest lateral drift (m) and
heading error (rad) over the run and whether it converged.  Nothing is tuned per row.
"""

from __future__ import annotations

import argparse
import sys

from rcsmflc.resources import MODELS_DIR
from rcsmflc.runs import scenario as scenarios
from rcsmflc.runs.runner import run

GRADES = {"rover-uphill": "flat / +5 % / +10 %", "rover-downhill": "flat / −10 % / −5 %"}
#: our two descriptions of one rover, and the first URDF example, at the scenarios' own speed
OURS = ("rover.xml", "rover.urdf", "diffbot.urdf")
SHORT_SEGMENTS = ("terrain.segments.0.length_m=10", "terrain.segments.1.length_m=20",
                  "terrain.segments.2.length_m=20")
#: (robot, speed m/s, extra overrides): a speed each reaches on its motors
EXAMPLES = (
    ("burger_like", 0.2, SHORT_SEGMENTS),
    ("freight_like", 1.0, ()),
    ("jackal_like", 1.5, ()),
    ("husky_like", 0.9, ()),
    ("fixed_caster", 1.0, ()),
    ("xacro_skid", 1.2, ("rover.xacro_args.namespace=bot_",)),
    ("absent_meshes", 1.0, ("rover.missing_meshes=primitive",)),
)


def _g(x) -> str:
    return "-" if x is None else f"{x:.3g}"


def _phases(res: dict) -> list[str]:
    ph = res["phases"]
    return [" / ".join(_g(p[k]) for p in ph)
            for k in ("settling_time_s", "final_abs_error", "max_abs_error")]


def _run(scenario: str, robot: str, overrides) -> dict:
    sets = [f"rover.robot={MODELS_DIR / robot}", *overrides]
    return run(scenarios.load(scenario, sets, "rcsmflc")).summary


def ours() -> str:
    lines = ["| robot, scenario | phase | settling s | final \\|e\\| m/s | max \\|e\\| m/s |",
             "|---|---|---|---|---|"]
    for robot in OURS:
        for scenario, grades in GRADES.items():
            res = _run(scenario, robot, ())
            lines.append(f"| {robot}, {scenario} | {grades} | " + " | ".join(_phases(res)) + " |")
    return "\n".join(lines)


def examples() -> str:
    lines = ["| robot, scenario, target | phase | settling s | final \\|e\\| m/s | max \\|e\\| m/s "
             "| drift m | heading rad | converged |", "|---|---|---|---|---|---|---|---|"]
    for robot, speed, extra in EXAMPLES:
        for scenario, grades in GRADES.items():
            res = _run(scenario, f"{robot}.urdf", (f"speed.target_mps={speed}", *extra))
            where = f"{scenario} (10/20/20 m)" if extra == SHORT_SEGMENTS else scenario
            lines.append(f"| {robot}, {where}, {speed} m/s | {grades} | "
                         + " | ".join(_phases(res))
                         + f" | {res['lateral_drift_m']:.2g} | {res['max_abs_heading_error_rad']:.2g}"
                         + f" | {'yes' if res['converged'] else 'no'} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--table", choices=("ours", "examples"), required=True)
    args = ap.parse_args(argv)
    print(ours() if args.table == "ours" else examples())
    return 0


if __name__ == "__main__":
    sys.exit(main())
