"""The golden check: every shipped scenario's ``--json`` under every controller, and every
shipped sweep's summary and results (a digest), against the copy kept in ``tests/golden/``.

Code that moves or gets faster must not move a result.  This runs the public command line
(``rcsmflc run NAME --controller C --json --no-rrd``, ``rcsmflc sweep SPEC --json``), so it
measures the same thing before and after any change to the package's insides::

    python tools/golden.py --write          # keep today's results as the golden copy
    python tools/golden.py --check          # exit 1 and name each field that moved
    python tools/golden.py --check --only welding   # the scenarios whose name starts so

Fields that measure the machine, not the control (``wall_time_s``, ``real_time_factor``,
a sweep's ``out`` path) are dropped.  A run a controller refuses (exit 2) is kept as its
exit status and message: refusing is behaviour too.

``--check`` compares exactly by default (the same machine, before and after a change);
``--rtol R`` compares every float to a relative tolerance instead, for another machine
(BLAS and CPUs differ in the 15th digit; the test suite uses 1e-9 on the welding runs).
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import hashlib
import json
import math
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
GOLDEN = ROOT / "tests" / "golden"
SCENARIOS = ROOT / "scenarios"
SWEEPS = SCENARIOS / "sweeps"
RULES = SCENARIOS / "rules" / "welding-step-rcsmflc.toml"
#: what measures the machine rather than the control
DROPPED = {"wall_time_s", "real_time_factor", "out", "recording"}


def _cli(*args: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONHASHSEED="0")
    return subprocess.run([sys.executable, "-m", "rcsmflc.cli", *args], capture_output=True,
                          text=True, env=env, cwd=ROOT)


def strip(value):
    """``value`` without the fields in :data:`DROPPED`, at any depth, and with the
    checkout's own folder written ``<checkout>`` (a sweep's lines name its robots' absolute
    paths): the copy holds for a clone anywhere."""
    if isinstance(value, str):
        return value.replace(str(ROOT), "<checkout>")
    if isinstance(value, dict):
        return {k: strip(v) for k, v in value.items() if k not in DROPPED}
    if isinstance(value, list):
        return [strip(v) for v in value]
    return value


def controllers() -> list[str]:
    out = _cli("list", "--controllers")
    if out.returncode == 0 and out.stdout.strip():
        return out.stdout.split()
    # the command line before `list --controllers` existed: the names its error message lists
    err = _cli("run", "welding-step", "--controller", "?", "--no-rrd").stderr
    allowed = err.split("allowed:")[1].split(")")[0]
    return [n.strip() for n in allowed.split(",")]


def scenario_names() -> list[str]:
    return sorted(p.stem for p in SCENARIOS.glob("*.toml"))


def run_case(scenario: str, controller: str) -> dict:
    args = ["run", scenario, "--controller", controller, "--json", "--no-rrd"]
    if controller == "rulebase":
        args += ["--set", f"controller.rulebase.file={RULES}"]
    out = _cli(*args)
    if out.returncode == 0:
        return strip(json.loads(out.stdout))
    return {"exit": out.returncode, "stderr": out.stderr.strip().splitlines()[-1:]}


def run_sweep(spec: Path) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        lines = Path(tmp) / "out.jsonl"
        out = _cli("sweep", str(spec), "--json", "--workers", "2", "--out", str(lines))
        if out.returncode != 0:
            return {"exit": out.returncode, "stderr": out.stderr.strip().splitlines()[-1:]}
        runs = [strip(json.loads(ln)) for ln in lines.read_text().splitlines() if ln.strip()]
        # every run's result is kept as a digest: a sweep is hundreds of runs (1.8 MB)
        text = json.dumps(runs, sort_keys=True, separators=(",", ":"))
        return {"summary": strip(json.loads(out.stdout)), "runs": len(runs),
                "runs_sha256": hashlib.sha256(text.encode()).hexdigest()}


def cases(only: str) -> list[tuple[str, str]]:
    return [(s, c) for s in scenario_names() if s.startswith(only) for c in controllers()]


def collect(only: str, sweeps: bool) -> dict[str, dict]:
    todo = cases(only)
    results: dict[str, dict] = {}
    with cf.ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as pool:
        futs = {pool.submit(run_case, s, c): f"{s}/{c}" for s, c in todo}
        for f in cf.as_completed(futs):
            results[futs[f]] = f.result()
    if sweeps:
        for spec in sorted(SWEEPS.glob("*.toml")):  # specs only: scenarios live in scenarios/
            if not only or spec.stem.startswith(only):
                results[f"sweep/{spec.stem}"] = run_sweep(spec)
    return dict(sorted(results.items()))


def differences(a, b, rtol: float, where: str = "") -> list[str]:
    """Where ``b`` differs from ``a``: exactly (rtol 0) or to a relative tolerance."""
    if isinstance(a, dict) and isinstance(b, dict):
        out = [f"{where}.{k}: only in the golden copy" for k in a if k not in b]
        out += [f"{where}.{k}: new" for k in b if k not in a]
        for k in a:
            if k in b:
                out += differences(a[k], b[k], rtol, f"{where}.{k}")
        return out
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return [f"{where}: {len(a)} items, now {len(b)}"]
        return [d for i, (x, y) in enumerate(zip(a, b)) for d in differences(x, y, rtol, f"{where}[{i}]")]
    if where.endswith("runs_sha256") and rtol > 0:
        return []  # a digest has no tolerance: the summary beside it is compared instead
    if (isinstance(a, float) and isinstance(b, (int, float)) and not isinstance(b, bool)
            and rtol > 0):
        if a == b or (math.isnan(a) and math.isnan(b)) or math.isclose(a, b, rel_tol=rtol, abs_tol=0):
            return []
        return [f"{where}: {a!r} -> {b!r}"]
    return [] if a == b else [f"{where}: {a!r} -> {b!r}"]


def golden_file(key: str) -> Path:
    return GOLDEN / (key.replace("/", "__") + ".json")


def load(key: str) -> dict | None:
    p = golden_file(key)
    return json.loads(p.read_text()) if p.exists() else None


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    mode = ap.add_mutually_exclusive_group(required=True)
    mode.add_argument("--write", action="store_true", help="keep today's results")
    mode.add_argument("--check", action="store_true", help="compare with the kept results")
    ap.add_argument("--only", default="", help="scenarios (and sweeps) whose name starts so")
    ap.add_argument("--no-sweeps", action="store_true", help="the scenarios only")
    ap.add_argument("--rtol", type=float, default=0.0, help="relative tolerance (0: exact)")
    args = ap.parse_args(argv)
    results = collect(args.only, not args.no_sweeps)
    if args.write:
        GOLDEN.mkdir(parents=True, exist_ok=True)
        for key, value in results.items():
            golden_file(key).write_text(json.dumps(value, indent=1, sort_keys=True) + "\n")
        print(f"golden: wrote {len(results)} results to {GOLDEN.relative_to(ROOT)}")
        return 0
    moved = 0
    for key, value in results.items():
        kept = load(key)
        if kept is None:
            print(f"{key}: no golden copy (run --write)")
            moved += 1
            continue
        diffs = differences(kept, json.loads(json.dumps(value)), args.rtol, key)
        if diffs:
            moved += 1
            print("\n".join(diffs[:8]) + (f"\n{key}: ... {len(diffs) - 8} more" if len(diffs) > 8 else ""))
    print(f"golden: {len(results) - moved} of {len(results)} identical"
          + (f" (rtol {args.rtol:g})" if args.rtol else ""))
    return 1 if moved else 0


if __name__ == "__main__":
    sys.exit(main())
