"""What the Rerun recording costs: ``rover-uphill`` with and without it, in one process.

    python tools/bench_logging.py [--scenario rover-uphill] [--repeats 11] [--set K=V ...] [--json]

"Without" is ``runner.run(scn)`` (what ``rcsmflc run --no-rrd`` does); "with" is
``runner.run(scn, bodies=True)`` (the extra pose sampling the 3-D view needs) followed by
``recording.write`` to a ``.rrd`` file, flushed, closed and renamed (what ``rcsmflc run``
does).  Both include building the MuJoCo model.  The two are interleaved, after one
untimed warm-up of each (imports, Rerun's thread pools, first-touch allocations); each
round's quotient with / without is taken and ``ratio`` is their median, so a drift of the
machine's speed between rounds (seen here: 1.5x within a minute) cancels within a round
(``ratio_of_medians`` is the plain quotient, for comparison; ``ratio_quartiles`` the
spread of the rounds' quotients).  The cold first write of the
process (Rerun starting its threads) is reported separately as ``cold_write_s``.

Wall times of a half-second run vary by +-15 % on a shared 2-core machine, more than the
recording costs, so two steadier figures come with the ratio: ``write_fraction``, the
time of the write alone over the round's run without it, and ``cpu_ratio``, the ratio in
process CPU time (all threads, Rerun's encoder included; other processes'
load does not count).  Importing rerun (about 0.35 s, once per process) is in neither.

``fixed_fraction`` is the recording's floor: each round also writes the same run cut to its
first and last sample (every series and every body's pose: the same entities, blueprint,
geoms, terrain and documents, a few kB of samples), timed over that round's run without a
recording.  What a recording of this content costs before a single sample is sent.

With ``--json`` stdout holds one object ``{"run_s_without", "run_s_with", "ratio", ...}``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from rcsmflc.config import ConfigError
from rcsmflc.runs import scenario as scenarios
from rcsmflc.runs.runner import RunResult, Trace, run
from rcsmflc.views import recording


def ends_only(result: RunResult) -> RunResult:
    """``result`` with every per-step and per-pose array cut to its first and last sample."""
    return dataclasses.replace(result, trace=_ends_only(result.trace))


def _ends_only(tr: Trace) -> Trace:
    """A trace (the run's, or the heading loop's in its extra) cut to its ends."""
    n = len(tr.t_s)
    n_pose = len(tr.extra.get("pose_step", ()))
    steps = np.unique([0, max(n - 1, 0)])[: n]
    pose_rows = np.unique([0, max(n_pose - 1, 0)])[: n_pose]

    def cut(a):
        if isinstance(a, Trace):
            return _ends_only(a)
        a = np.asarray(a)
        if a.ndim and len(a) == n:
            return a[steps]
        if a.ndim and len(a) == n_pose:
            return a[pose_rows]
        return a

    fields = {f.name: cut(getattr(tr, f.name)) for f in dataclasses.fields(Trace)
              if f.name != "extra"}
    extra = {k: cut(v) for k, v in tr.extra.items()}
    return Trace(**fields, extra=extra)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="rover-uphill")
    ap.add_argument("--repeats", type=int, default=11,
                    help="timed rounds (median; single rounds here spread 0.8-1.3)")
    ap.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    if args.repeats < 1:
        print("bench_logging: error: --repeats must be >= 1", file=sys.stderr)
        return 2
    try:
        scn = scenarios.load(args.scenario, args.overrides)
    except ConfigError as exc:
        print(f"bench_logging: error: {exc}", file=sys.stderr)
        return 2

    with tempfile.TemporaryDirectory() as tmp:
        target = Path(tmp) / "bench.rrd"

        def without() -> tuple[float, float]:
            c0, t0 = time.process_time(), time.perf_counter()
            run(scn)
            return time.perf_counter() - t0, time.process_time() - c0

        def with_recording() -> tuple[float, float, float, RunResult]:
            c0, t0 = time.process_time(), time.perf_counter()
            result = run(scn, bodies=True)
            t1 = time.perf_counter()
            recording.write([result], target)
            t2 = time.perf_counter()
            return t2 - t0, t2 - t1, time.process_time() - c0, result

        def floor_write(result: RunResult) -> float:
            t0 = time.perf_counter()
            recording.write([ends_only(result)], target)
            return time.perf_counter() - t0

        without()
        _, cold_write, _, result = with_recording()  # warm-up: Rerun's first write starts its threads
        size = target.stat().st_size
        floor_write(result)
        floor_size = target.stat().st_size
        t_without, t_with, t_write, c_without, c_with, t_floor = [], [], [], [], [], []
        for _ in range(args.repeats):
            wall, cpu = without()
            t_without.append(wall)
            c_without.append(cpu)
            total, write, cpu, result = with_recording()
            t_with.append(total)
            t_write.append(write)
            c_with.append(cpu)
            t_floor.append(floor_write(result))

    quotients = [w / wo for w, wo in zip(t_with, t_without)]
    out = {
        "scenario": scn.name,
        "repeats": args.repeats,
        "run_s_without": statistics.median(t_without),
        "run_s_with": statistics.median(t_with),
        "ratio": statistics.median(quotients),
        # the spread of single rounds: how far one bench run's median can be trusted
        "ratio_quartiles": statistics.quantiles(quotients, n=4)[::2] if len(quotients) > 1
        else [quotients[0]] * 2,
        "ratio_of_medians": statistics.median(t_with) / statistics.median(t_without),
        "write_s": statistics.median(t_write),
        "write_fraction": statistics.median(w / wo for w, wo in zip(t_write, t_without)),
        "cpu_s_without": statistics.median(c_without),
        "cpu_s_with": statistics.median(c_with),
        "cpu_ratio": statistics.median(w / wo for w, wo in zip(c_with, c_without)),
        "fixed_write_s": statistics.median(t_floor),
        "fixed_fraction": statistics.median(f / wo for f, wo in zip(t_floor, t_without)),
        "cold_write_s": cold_write,
        "rrd_bytes": size,
        "fixed_rrd_bytes": floor_size,
        "all_s_without": t_without,
        "all_s_with": t_with,
    }
    if args.json:
        print(json.dumps(out))
    else:
        print(f"{scn.name}: run without recording {out['run_s_without']:.3f} s, with "
              f"{out['run_s_with']:.3f} s (ratio {out['ratio']:.3f}, rounds' quartiles "
              f"{out['ratio_quartiles'][0]:.3f}-{out['ratio_quartiles'][1]:.3f}); writing the file "
              f"{out['write_s'] * 1e3:.1f} ms = {100 * out['write_fraction']:.1f} % of the run "
              f"(first write of the process {cold_write * 1e3:.1f} ms, {size / 1e6:.1f} MB); the same "
              f"entities with two samples each {out['fixed_write_s'] * 1e3:.1f} ms = "
              f"{100 * out['fixed_fraction']:.1f} % ({floor_size / 1e3:.0f} kB); CPU "
              f"ratio {out['cpu_ratio']:.3f}; medians of {args.repeats} interleaved rounds")
    return 0


if __name__ == "__main__":
    sys.exit(main())
