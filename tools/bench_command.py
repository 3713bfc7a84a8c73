"""The whole command's cost: ``rcsmflc run SCENARIO`` from start to exit, recording written.

    python tools/bench_command.py [--scenario rover-uphill] [--repeats 5] [--json] [--check]

Runs the command ``repeats`` times in an empty temporary folder (as a user would, writing
``recordings/<scenario>-rcsmflc.rrd``) and reports the median wall time from start to exit,
the stepping loop's own ``wall_time_s`` (the run's ``--json``), and their ratio.  SPEC §5
asks for the whole command under about 2x its stepping loop (imports, building the world,
the metrics and the recording are the rest); issue 26 for at most 1.2 s on rover-uphill on
its 2-core machine.  ``--check`` exits 1 when the ratio is above 2 or the command above 1.2 s.

One uncounted run comes first, with bytecode writing allowed even where the environment
forbids it (``PYTHONDONTWRITEBYTECODE``, set on this project's machines): a user's second
command reads the compiled modules the first wrote; without them every command recompiles
about 580 modules (0.3 s here), which measures the environment, not the command.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

#: the whole command against its stepping loop (SPEC §5: "under about 2x")
RATIO_GOAL = 2.0
#: the whole command on rover-uphill (issue 26)
COMMAND_GOAL_S = 1.2
#: as a user's shell: compiled modules written once and read after
ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}


def once(scenario: str, folder: str) -> tuple[float, float]:
    """Wall seconds of one command, and its stepping loop's (from its own --json)."""
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-m", "rcsmflc.cli", "run", scenario, "--json"],
                         capture_output=True, text=True, cwd=folder, check=True, env=ENV)
    wall = time.perf_counter() - t0
    return wall, json.loads(out.stdout)["wall_time_s"]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenario", default="rover-uphill")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--check", action="store_true",
                    help=f"exit 1 when the command takes more than {COMMAND_GOAL_S} s or "
                         f"{RATIO_GOAL}x its loop")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as folder:
        once(args.scenario, folder)  # uncounted: writes the compiled modules
        rounds = [once(args.scenario, folder) for _ in range(args.repeats)]
    whole = statistics.median(w for w, _ in rounds)
    loop = statistics.median(s for _, s in rounds)
    out = {"scenario": args.scenario, "repeats": args.repeats, "command_s": whole,
           "stepping_loop_s": loop, "ratio": whole / loop,
           "command_s_each": [w for w, _ in rounds]}
    if args.json:
        print(json.dumps(out))
    else:
        print(f"rcsmflc run {args.scenario} (recording written), median of {args.repeats}: "
              f"{whole:.3f} s; its stepping loop {loop:.3f} s; ratio {whole / loop:.2f} "
              f"(goals: <= {COMMAND_GOAL_S} s, ratio <= {RATIO_GOAL})")
    failed = []
    if whole / loop > RATIO_GOAL:
        failed.append(f"{whole / loop:.2f}x the stepping loop, above {RATIO_GOAL}")
    if whole > COMMAND_GOAL_S:
        failed.append(f"{whole:.3f} s, above {COMMAND_GOAL_S} s")
    if args.check and failed:
        print(f"bench_command: {'; '.join(failed)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
