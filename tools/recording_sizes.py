"""The size of the recording of every shipped rover scenario with every shipped robot.

    python tools/recording_sizes.py [--rate HZ] [--compare] [--only TEXT] [--json]

A case is a shipped rover scenario (``scenarios/rover-*.toml``) driven by a shipped robot
(``models/*.urdf``, ``models/rover.xml``) the way docs/robots.md drives them: at the
scenario's speed, or at the example robot's documented speed (:data:`SPEEDS_MPS`) when it is
slower; a case whose default time limit the step cap refuses at that speed runs with the
longest time limit the cap allows (``rover.max_duration_s``), as docs/robots.md drives the
burger_like over the full-length cases.  Each
case runs once with ``rcsmflc`` (the 3-D poses included) and its recording is written
twice, at the default rate (:data:`rcsmflc.views.recording.DEFAULT_RATE_HZ`, or ``--rate``)
and at the full rate (every sample, ``recording.rate_hz = 0``); ``--compare`` adds the
recording ``rcsmflc compare`` writes (every controller it runs by default on the case, at
both rates).  A case the robot cannot drive (a grade or cross slope beyond it) is listed
with the reason.  The table, largest first, is printed in MB (10^6 bytes) of the ``.rrd``
file.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
from pathlib import Path

from rcsmflc.config import ConfigError
from rcsmflc.resources import ROOT
from rcsmflc.runs import laws
from rcsmflc.runs import scenario as scenarios
from rcsmflc.runs.runner import run
from rcsmflc.views import recording

#: the example robots' speeds in docs/robots.md's table, m/s (below their top speeds)
SPEEDS_MPS = {"burger_like": 0.2, "freight_like": 1.0, "jackal_like": 1.5, "husky_like": 0.9,
              "fixed_caster": 1.0, "xacro_skid": 1.2, "absent_meshes": 1.0}
#: overrides the example robots need to load (docs/robots.md)
ROBOT_SETS = {"absent_meshes": ["rover.missing_meshes=primitive"],
              "xacro_skid": ["rover.xacro_args.namespace=\"bot_\""]}
LIMIT_MB = 30.0


def robots() -> list[Path]:
    models = ROOT / "models"
    return sorted(models.glob("*.urdf")) + [models / "rover.xml"]


def rover_scenarios() -> list[str]:
    return [n for n in sorted(scenarios.builtin()) if scenarios.load(n).plant == "rover"]


def case_sets(name: str, robot: Path) -> tuple[list[str], str]:
    """The overrides of a case and what they say (speed, time limit)."""
    scn = scenarios.load(name)
    speed = min(scn.speed.target_mps, SPEEDS_MPS.get(robot.stem, scn.speed.target_mps))
    sets = [f"speed.target_mps={speed!r}", *ROBOT_SETS.get(robot.stem, [])]
    try:
        laws.load(name, sets, "rcsmflc", None, str(robot))
        return sets, f"{speed:g} m/s"
    except ConfigError as exc:
        if "steps" not in str(exc):
            raise
    # the default time limit (twice the time at the speed) is over the step cap: the longest
    # the cap allows, as docs/robots.md drives the burger_like (the run ends at the terrain's
    # end, well before it)
    limit_s = math.floor(scenarios.MAX_STEPS * scn.rover.timestep_s) - 1.0
    sets.append(f"rover.max_duration_s={limit_s!r}")
    return sets, f"{speed:g} m/s, time limit {limit_s:g} s"


def compare_names(scn) -> list[str]:
    """The controllers ``rcsmflc compare`` runs by default on ``scn``."""
    from rcsmflc.cli import applicable_controllers

    return applicable_controllers(scn)


def size_mb(results, names, rate_hz: float, folder: Path) -> float:
    path = folder / "case.rrd"
    recording.write(results, path, names=names, rate_hz=rate_hz)
    size = path.stat().st_size / 1e6
    path.unlink()
    return size


def measure(name: str, robot: Path, rate_hz: float, compare: bool, folder: Path) -> dict:
    row = {"scenario": name, "robot": robot.name}
    try:
        sets, row["case"] = case_sets(name, robot)
        scn = laws.load(name, sets, "rcsmflc", None, str(robot))
        res = run(scn, partial=True, bodies=True)
    except ConfigError as exc:
        row["error"] = str(exc).splitlines()[0]
        return row
    row["steps"] = res.summary["steps"]
    row["sim_s"] = res.summary["sim_time_s"]
    row["run_mb"] = size_mb([res], None, rate_hz, folder)
    row["run_full_mb"] = size_mb([res], None, 0.0, folder)
    if compare:
        names = compare_names(scn)
        results = [res if n == "rcsmflc" else
                   run(laws.load(name, sets, n, None, str(robot)), partial=True, bodies=True)
                   for n in names]
        row["compare"] = names
        row["compare_mb"] = size_mb(results, names, rate_hz, folder)
        row["compare_full_mb"] = size_mb(results, names, 0.0, folder)
    return row


def table(rows: list[dict], rate_hz: float) -> str:
    ok = sorted((r for r in rows if "error" not in r),
                key=lambda r: -max(r["run_mb"], r.get("compare_mb", 0.0)))
    compare = any("compare_mb" in r for r in ok)
    head = ["scenario", "robot", "case", "steps", "sim s", f"run MB ({rate_hz:g} Hz)",
            "run MB (full)"]
    if compare:
        head += [f"compare MB ({rate_hz:g} Hz)", "compare MB (full)"]
    lines = [head]
    for r in ok:
        cells = [r["scenario"], r["robot"], r["case"], str(r["steps"]), f"{r['sim_s']:.0f}",
                 f"{r['run_mb']:.1f}", f"{r['run_full_mb']:.1f}"]
        if compare:
            cells += [f"{r['compare_mb']:.1f}", f"{r['compare_full_mb']:.1f}"]
        lines.append(cells)
    widths = [max(len(c[i]) for c in lines) for i in range(len(head))]
    out = ["  ".join(c.ljust(w) if i < 3 else c.rjust(w)
                     for i, (c, w) in enumerate(zip(cells, widths))) for cells in lines]
    out += [f"not run: {r['scenario']} with {r['robot']}: {r['error']}"
            for r in rows if "error" in r]
    if ok:
        worst = max(max(r["run_mb"], r.get("compare_mb", 0.0)) for r in ok)
        out.append(f"largest at {rate_hz:g} Hz: {worst:.1f} MB (limit {LIMIT_MB:g} MB)")
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rate", type=float, default=recording.DEFAULT_RATE_HZ,
                    help="recording.rate_hz of the bounded recordings (default: %(default)s)")
    ap.add_argument("--compare", action="store_true",
                    help="also the compare recordings (every controller: about 5x the time)")
    ap.add_argument("--only", default="", help="cases whose scenario or robot contains TEXT")
    ap.add_argument("--json", action="store_true", help="one JSON object per case")
    args = ap.parse_args(argv)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in rover_scenarios():
            for robot in robots():
                if args.only and args.only not in name and args.only not in robot.name:
                    continue
                row = measure(name, robot, args.rate, args.compare, Path(tmp))
                rows.append(row)
                if args.json:
                    print(json.dumps(row), flush=True)
                else:
                    print(f"  {name} {robot.name}: " + (row.get("error") or
                          f"{row['run_mb']:.1f} MB"), file=sys.stderr, flush=True)
    if not args.json:
        print(table(rows, args.rate))
    worst = max((max(r["run_mb"], r.get("compare_mb", 0.0)) for r in rows if "error" not in r),
                default=0.0)
    return 0 if worst <= LIMIT_MB else 1


if __name__ == "__main__":
    sys.exit(main())
