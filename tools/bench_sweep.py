"""Sweep throughput: the same fixed sweep of short runs with 1 worker and with 2.

    python tools/bench_sweep.py [--rounds 3] [--json]

The sweep: welding-step, welding-ramp-up and welding-ramp-down (15 s simulated each, tens of
ms of wall time) x rcsmflc, pid x 100 seeded draws of the measurement noise = 600 runs.  Each
round runs the whole command (`rcsmflc sweep SPEC --workers N --quiet`, in this process:
spec validation, the spawned pool's start-up, the runs, the file) with 1 worker, then with 2
(interleaved, so a load from elsewhere on the machine hits both alike); the figures are the
medians over the rounds.  ``--json`` prints ``{"runs_per_s_1", "runs_per_s_2", "speedup",
"runs", "rounds", "seconds_1", "seconds_2"}``.  Target on a 2-core machine: speedup >= 1.7.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from rcsmflc import cli  # noqa: E402

SPEC = """
scenarios = ["welding-step", "welding-ramp-up", "welding-ramp-down"]
controllers = ["rcsmflc", "pid"]
seeds = [0]
[random]
samples = 100
"welding.noise_std" = [0.0, 0.5]
"""


def one(spec: Path, out: Path, workers: int) -> tuple[float, int]:
    out.unlink(missing_ok=True)
    buf = io.StringIO()
    t0 = time.perf_counter()
    with contextlib.redirect_stdout(buf):
        status = cli.main(["sweep", str(spec), "--workers", str(workers), "--out", str(out),
                           "--json"])
    dt = time.perf_counter() - t0
    if status != 0:
        raise SystemExit(f"bench_sweep: the sweep exited {status}")
    return dt, json.loads(buf.getvalue())["runs"]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        spec = Path(tmp) / "bench.toml"
        spec.write_text(SPEC)
        out = Path(tmp) / "bench.jsonl"
        t1, t2 = [], []
        runs = 0
        for _ in range(a.rounds):
            dt, runs = one(spec, out, 1)
            t1.append(dt)
            dt, runs = one(spec, out, 2)
            t2.append(dt)
    s1, s2 = statistics.median(t1), statistics.median(t2)
    data = {"runs_per_s_1": runs / s1, "runs_per_s_2": runs / s2, "speedup": s1 / s2,
            "runs": runs, "rounds": a.rounds, "seconds_1": t1, "seconds_2": t2}
    if a.json:
        print(json.dumps(data))
    else:
        print(f"{runs} runs: 1 worker {data['runs_per_s_1']:.1f} runs/s, 2 workers "
              f"{data['runs_per_s_2']:.1f} runs/s, speedup {data['speedup']:.2f} "
              f"(medians of {a.rounds} interleaved rounds)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
