"""``rcsmflc sweep SPEC.toml``: many runs over scenarios, robots, controllers, seeds and
parameters, on local processes (default) or a Dask cluster (``--address``).

The spec (TOML)::

    description = "..."                 # optional, one line
    scenario = "rover-uphill"           # or scenarios = [...]; a path is relative to the spec
    controllers = ["rcsmflc", "pid"]    # default: each scenario's own controller
    seeds = [0, 1, 2]                   # or seeds = 3 (0..2); default: the scenario's seed
    robots = ["rover", "mybot.urdf"]    # rover scenarios only: a shipped robot's name, or a
                                        # path relative to the spec's folder
    seed = 0                            # the sweep's own seed, for the [random] draws
    [grid]                              # every combination of these dotted keys
    "rover.payload_kg" = [0.0, 12.0]
    [random]                            # `samples` seeded uniform draws in [lo, hi]
    samples = 50
    "terrain.segments.1.grade" = [-0.15, 0.15]

Every path in the spec (scenarios, robots, a path-valued key's values such as
``"controller.rulebase.file"``) is relative to the spec's folder; ``rcsmflc sweep SPEC --set
KEY=VALUE`` (applied to every run, its paths relative to the working directory) and ``--limit
N`` (the first N tasks, in the spec's order) vary a sweep from the command line.

A task is one run; its id is a hash of what defines it (scenario as written, robot, controller,
seed, overrides, and the command line's ``--set``), so it is the same whatever the order, the
worker count or the executor, and a resumed file matches the same spec's tasks.  Each worker
returns complete JSON lines; the parent appends each as one ``write`` (a line is whole or
absent) and, once every task has its line, rewrites the file in task order (a temporary file
renamed), so a finished sweep's file is the same, wall-clock fields aside, however it was run.

Validation (exit 2, before any run): the spec's own keys and types; then each scenario is
loaded (``scenario.load``) for every robot x controller, and once more with each dotted key
alone at each of its grid values and at both ends of its random range, so an unknown key, a key
of the other plant, a list index past the list and a value out of its range are refused naming
the spec's field.  A combination of valid values that cannot run (a grade beyond the robot's
motors, a plant fault) is a run's error line, and the sweep goes on.
"""

from __future__ import annotations

import concurrent.futures as cf
import hashlib
import itertools
import json
import math
import multiprocessing
import os
import queue
import signal
import socket
import struct
import sys
import threading
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..config import ConfigError, show
from ..control import base as controllers
from . import laws
from . import scenario as scenarios
from .metrics import judged_phases as graded
from .metrics import nearest_rank, run_iae, run_settling, settling_summary
from .scenario import toml_literal
from .stops import stop_name, stop_status

#: the most runs one spec may make (more is a typo, not a study: at ~0.5 s a rover run,
#: 100,000 runs are ~14 h on two cores)
MAX_RUNS = 100_000
#: the most recordings ``--rrd worst:K`` writes per controller
MAX_WORST = 100
SPEC_KEYS = ("description", "scenario", "scenarios", "controllers", "seeds", "robots", "seed",
             "grid", "random")
#: the run summary's wall-clock fields: the only ones that differ between two runs of a task
WALL_CLOCK_FIELDS = ("wall_time_s", "real_time_factor")
#: tasks per batch sent to a worker at most (a batch's lines arrive together)
MAX_BATCH = 8
#: batches per worker at least (so the last ones balance the load)
BATCHES_PER_WORKER = 6
DEFAULT_OUT_DIR = Path("sweeps")
#: seconds to reach a Dask scheduler and read its handshake (``--address``)
CONNECT_TIMEOUT_S = 10.0
#: ``--worker-timeout``: seconds a Dask cluster may have no worker while tasks remain
DEFAULT_WORKER_TIMEOUT_S = 60.0
#: seconds between two looks at the cluster while its tasks run
POLL_S = 0.5


# -- the spec ---------------------------------------------------------------------------------
@dataclass(frozen=True)
class Task:
    """One run of the sweep."""

    index: int
    id: str
    scenario: str                 # as written in the spec
    ref: str                      # what scenario.load takes (a built-in name or an absolute path)
    controller: str
    seed: int
    robot: str | None             # as written in the spec
    robot_path: str | None        # absolute path
    overrides: tuple[tuple[str, Any], ...]
    #: the run's ``--set`` assignments: the command line's, then the task's overrides and
    #: robot, every path made absolute
    assignments: tuple[str, ...] = ()
    #: the command line's ``--set`` (as given), applied to every run
    sets: tuple[str, ...] = ()

    def head(self) -> dict:
        head = {"task": self.id, "scenario": self.scenario, "controller": self.controller,
                "seed": self.seed, "robot": self.robot, "overrides": dict(self.overrides)}
        if self.sets:
            head["set"] = list(self.sets)
        return head

    def set_args(self) -> list[str]:
        return list(self.assignments)


@dataclass
class Spec:
    name: str
    path: Path
    tasks: list[Task] = field(default_factory=list)


def _check_value(v: Any, where: str) -> None:
    if isinstance(v, bool) or isinstance(v, (int, str)):
        return
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ConfigError(f"{where}: must be finite, got {show(v)}")
        return
    if isinstance(v, list):
        for i, x in enumerate(v):
            _check_value(x, f"{where}[{i}]")
        return
    raise ConfigError(f"{where}: a value must be a number, a string, a boolean or an array "
                      f"of them, got {type(v).__name__} {show(v)}")


def _key_name(section: str, key: str) -> str:
    return f'{section}."{key}"'


def _check_dotted(section: str, key: str) -> None:
    parts = key.split(".")
    if not key.strip() or not all(p.strip() for p in parts):
        raise ConfigError(f"{_key_name(section, key)}: not a dotted scenario key "
                          f"(like \"rover.payload_kg\" or \"terrain.segments.1.grade\")")


def _strings(data: dict, key: str) -> list[str]:
    v = data[key]
    if not isinstance(v, list) or not v:
        raise ConfigError(f"{key}: must be a non-empty array of strings, got {show(v)}")
    for i, x in enumerate(v):
        if not isinstance(x, str) or not x.strip():
            raise ConfigError(f"{key}[{i}]: must be a non-empty string, got {show(x)}")
    dup = sorted({x for x in v if v.count(x) > 1})
    if dup:
        raise ConfigError(f"{key}: {dup[0]!r} given twice")
    return list(v)


def _int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _resolve_scenario(ref: str, folder: Path) -> str:
    if ref in scenarios.builtin():
        return ref
    p = Path(ref)
    return str(p if p.is_absolute() else (folder / p).resolve())


def _resolve_robot(ref: str, folder: Path, origin: str, where: str) -> str:
    """A spec's robot: a shipped robot's name, or a path relative to the spec's folder."""
    try:
        return scenarios.resolve_path(ref, folder, origin, "rover.robot")
    except ConfigError as exc:
        raise ConfigError(f"{where}{str(exc).removeprefix('rover.robot')}") from None


def _assignment(key: str, value: Any, folder: Path, origin: str) -> str:
    """``KEY=VALUE`` for the scenario loader, a path-valued key's paths made absolute from
    ``folder`` (the spec's)."""
    return f"{key}={toml_literal(scenarios.resolve_field(key, value, folder, origin))}"


def _command_line_sets(sets, grid: dict, ranges: dict, robots) -> tuple[str, ...]:
    """``sweep --set``'s assignments, paths made absolute from the working directory; a key
    the spec itself varies is refused (which would win is no question to leave open)."""
    out = []
    for a in sets:
        if "=" not in a:
            raise ConfigError(f"--set: expected KEY=VALUE, got {a!r}")
        key, text = a.split("=", 1)
        key = key.strip()
        if key in grid or key in ranges:
            section = "grid" if key in grid else "random"
            raise ConfigError(f"--set {key}: the spec varies it ({_key_name(section, key)}); "
                              f"give one of the two")
        if key == "rover.robot" and robots:
            raise ConfigError("--set rover.robot: the spec lists robots = [...]; give one of "
                              "the two")
        value = scenarios.resolve_field(key, scenarios.parse_value(text), Path.cwd(),
                                        "on the command line")
        out.append(f"{key}={toml_literal(value)}")
    return tuple(out)


def load_spec(path: str | Path, sets: list[str] | tuple[str, ...] = (),
              limit: int | None = None) -> Spec:
    """Read and validate a sweep spec; its tasks in spec order.  ConfigError on bad input.

    ``sets``: ``--set KEY=VALUE`` assignments applied to every run (checked as the spec's
    own keys are); ``limit``: only the first ``limit`` tasks."""
    path = Path(path)
    if limit is not None and not 1 <= limit <= MAX_RUNS:
        raise ConfigError(f"--limit: must be in [1, {MAX_RUNS}], got {limit}")
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"spec: cannot read {path}: {exc.strerror}") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(f"spec: {path} is not UTF-8 text (byte {exc.start})") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"spec: {path} is not valid TOML: {exc}") from None
    folder = path.resolve().parent
    origin = f"in {path}"
    unknown = [k for k in data if k not in SPEC_KEYS]
    if unknown:
        raise ConfigError(f"unknown key {unknown[0]!r} in the spec (allowed: {', '.join(SPEC_KEYS)})")
    if "description" in data and not isinstance(data["description"], str):
        raise ConfigError(f"description: must be a string, got {show(data['description'])}")
    # scenarios
    if ("scenario" in data) == ("scenarios" in data):
        raise ConfigError("scenario: give exactly one of scenario = \"NAME\" or scenarios = [...]")
    if "scenario" in data:
        if not isinstance(data["scenario"], str) or not data["scenario"].strip():
            raise ConfigError(f"scenario: must be a scenario name or .toml path, got "
                              f"{show(data['scenario'])}")
        scn_refs, scn_field = [data["scenario"]], "scenario"
    else:
        scn_refs, scn_field = _strings(data, "scenarios"), "scenarios"
    ctl_names = None
    if "controllers" in data:
        ctl_names = _strings(data, "controllers")
        known = controllers.names()
        for i, c in enumerate(ctl_names):
            if c not in known:
                raise ConfigError(f"controllers[{i}]: unknown controller {c!r} (known: "
                                  f"{', '.join(known)})")
    seeds = None
    if "seeds" in data:
        s = data["seeds"]
        if _int(s):
            if not 1 <= s <= MAX_RUNS:
                raise ConfigError(f"seeds: a count must be in [1, {MAX_RUNS}], got {s}")
            seeds = list(range(s))
        elif isinstance(s, list) and s:
            for i, x in enumerate(s):
                if not _int(x) or not 0 <= x <= scenarios.MAX_SEED:
                    raise ConfigError(f"seeds[{i}]: must be an integer in [0, "
                                      f"{scenarios.MAX_SEED}], got {show(x)}")
            dup = sorted({x for x in s if s.count(x) > 1})
            if dup:
                raise ConfigError(f"seeds: {dup[0]} given twice")
            seeds = list(s)
        else:
            raise ConfigError(f"seeds: must be a count (seeds = 3 means 0, 1, 2) or a non-empty "
                              f"array of integers, got {show(s)}")
    sweep_seed = data.get("seed", 0)
    if not _int(sweep_seed) or not 0 <= sweep_seed < 2**63:
        raise ConfigError(f"seed: the sweep's seed (for [random]) must be an integer in "
                          f"[0, 2^63), got {show(sweep_seed)}")
    robots = _strings(data, "robots") if "robots" in data else None
    robot_paths = ([_resolve_robot(r, folder, origin, f"robots[{i}]")
                    for i, r in enumerate(robots)] if robots else None)
    # grid
    grid = data.get("grid", {})
    if not isinstance(grid, dict):
        raise ConfigError(f"grid: must be a table of dotted keys, got {show(grid)}")
    for k, vals in grid.items():
        _check_dotted("grid", k)
        where = _key_name("grid", k)
        if isinstance(vals, dict):
            raise ConfigError(f"{where}: must be an array of values; a dotted key is one quoted "
                              f"string (\"{k}.x\" = [...]), not a table")
        if not isinstance(vals, list):
            raise ConfigError(f"{where}: must be an array of values, got {show(vals)}")
        if not vals:
            raise ConfigError(f"{where}: the array is empty (give at least one value)")
        for i, v in enumerate(vals):
            _check_value(v, f"{where}[{i}]")
        canon = [json.dumps(v) for v in vals]
        dup = [v for v, c in zip(vals, canon) if canon.count(c) > 1]
        if dup:
            raise ConfigError(f"{where}: {show(dup[0])} given twice")
    # random
    rnd = data.get("random", {})
    if not isinstance(rnd, dict):
        raise ConfigError(f"random: must be a table (samples = N and dotted keys = [lo, hi]), "
                          f"got {show(rnd)}")
    ranges = {k: v for k, v in rnd.items() if k != "samples"}
    samples = rnd.get("samples")
    if samples is not None and (not _int(samples) or not 1 <= samples <= MAX_RUNS):
        raise ConfigError(f"random.samples: must be an integer in [1, {MAX_RUNS}], got "
                          f"{show(samples)}")
    if samples is not None and not ranges:
        raise ConfigError(f"random.samples: = {samples} but [random] has no ranges (give "
                          f"\"dotted.key\" = [lo, hi])")
    if ranges and samples is None:
        first = _key_name("random", next(iter(ranges)))
        raise ConfigError(f"random.samples: missing (how many draws of {first}"
                          f"{' and the others' if len(ranges) > 1 else ''})")
    for k, r in ranges.items():
        _check_dotted("random", k)
        where = _key_name("random", k)
        if k in grid:
            raise ConfigError(f"{where}: also in [grid] (a key is swept one way)")
        if (not isinstance(r, list) or len(r) != 2
                or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in r)):
            raise ConfigError(f"{where}: must be [lo, hi], two numbers, got {show(r)}")
        _check_value([float(x) for x in r], where)
        if r[0] > r[1]:
            raise ConfigError(f"{where}: lo = {show(r[0])} > hi = {show(r[1])}")
    if robots is not None and ("rover.robot" in grid or "rover.robot" in ranges):
        raise ConfigError('grid."rover.robot": not with robots = [...] (give the robots there)')
    cli_sets = _command_line_sets(sets, grid, ranges, robots)
    # the count, before anything is loaded
    n_seeds = len(seeds) if seeds is not None else 1
    combos = math.prod(len(v) for v in grid.values())
    n = (len(scn_refs) * (len(robots) if robots else 1) * (len(ctl_names) if ctl_names else 1)
         * n_seeds * combos * max(samples or 0, 1))
    if n > MAX_RUNS:
        raise ConfigError(f"the spec makes {n:,} runs (scenarios x robots x controllers x seeds x "
                          f"grid combinations x samples), more than {MAX_RUNS:,}")
    # the random draws: from the spec's seed only, the same for every other dimension
    draws: list[tuple[tuple[str, Any], ...]] = [()]
    if ranges:
        import numpy as np

        rng = np.random.default_rng(np.random.SeedSequence(sweep_seed))
        cols = []
        for lo, hi in ranges.values():
            if _int(lo) and _int(hi):  # integer ends: integers drawn, both ends included
                cols.append([int(x) for x in rng.integers(lo, hi, size=samples, endpoint=True)])
            else:
                cols.append([float(x) for x in rng.uniform(float(lo), float(hi), size=samples)])
        draws = [tuple((k, cols[j][i]) for j, k in enumerate(ranges)) for i in range(samples)]
    # validation by the scenario loader, naming the spec's field
    refs = [_resolve_scenario(r, folder) for r in scn_refs]
    tasks: list[Task] = []
    for si, (written, ref) in enumerate(zip(scn_refs, refs)):
        swhere = f"{scn_field}[{si}]" if scn_field == "scenarios" else "scenario"
        try:
            base = laws.load(ref, cli_sets)
        except ConfigError as exc:
            raise ConfigError(f"{swhere} {written!r}: {exc}") from None
        if robots and base.plant != "rover":
            raise ConfigError(f"robots: {swhere} {written!r} is not a rover scenario (plant = "
                              f"{base.plant!r}); robots are for rover scenarios only")
        s_seeds = seeds if seeds is not None else [base.seed]
        s_ctls = ctl_names if ctl_names is not None else [base.controller_name]
        for ri, (robot, rpath) in enumerate(zip(robots or [None], robot_paths or [None])):
            rset = [*cli_sets] + ([] if rpath is None else
                                  [f"rover.robot={toml_literal(rpath)}"])
            for ctl in s_ctls:
                context = f"{swhere} {written!r}, controller {ctl!r}" + (
                    f", robots[{ri}] {robot!r}" if robot else "")
                try:
                    laws.load(ref, rset, ctl, s_seeds[0])
                except ConfigError as exc:
                    raise ConfigError(f"{context}: {exc}") from None
                checks = [(_key_name("grid", k), k, v) for k, vals in grid.items() for v in vals]
                checks += [(_key_name("random", k), k, v) for k, r in ranges.items() for v in r]
                for where, k, v in checks:
                    try:
                        laws.load(ref, [*rset, _assignment(k, v, folder, origin)], ctl,
                                  s_seeds[0])
                    except ConfigError as exc:
                        raise ConfigError(f"{where} = {show(v)} ({context}): "
                                          f"{str(exc).removeprefix('--set: ')}") from None
                for seed in s_seeds:
                    for combo in itertools.product(*grid.values()):
                        fixed = tuple(zip(grid, combo))
                        for drawn in draws:
                            ov = fixed + drawn
                            what = [written, robot, ctl, seed, [list(x) for x in ov]]
                            if sets:  # the ids of a sweep without --set stay as they were
                                what.append(list(cli_sets))
                            ident = json.dumps(what, separators=(",", ":"))
                            tid = hashlib.sha256(ident.encode()).hexdigest()[:16]
                            assignments = (*cli_sets, *(_assignment(k, v, folder, origin)
                                                        for k, v in ov), *rset[len(cli_sets):])
                            tasks.append(Task(len(tasks), tid, written, ref, ctl, seed, robot,
                                              rpath, ov, assignments, tuple(sets)))
    ids = [t.id for t in tasks]
    if len(set(ids)) != len(ids):  # the same run twice (the same scenario under two spellings)
        raise ConfigError("the spec makes the same run twice (a scenario or robot listed twice "
                          "under two names?)")
    return Spec(name=path.stem, path=path, tasks=tasks[:limit])


# -- the workers --------------------------------------------------------------------------------
def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def run_task(task: Task) -> str:
    """Run one task; its JSON line (never raises but for Ctrl-C)."""
    from ..plants.base import PlantFault
    from .runner import run

    line = task.head()
    try:
        scn = scenarios.load(task.ref, task.set_args(), task.controller, task.seed)
        line["result"] = run(scn).summary
    except ConfigError as exc:
        line["error"] = _one_line(f"cannot run: {exc}")
    except PlantFault as exc:
        line["error"] = _one_line(f"plant fault: {exc}")
    except FloatingPointError as exc:
        line["error"] = _one_line(f"numerical error: {exc}")
    except Exception as exc:  # a bug shows in its line, and the sweep goes on
        line["error"] = _one_line(f"internal error {type(exc).__name__}: {exc}")
    return json.dumps(line)


def run_batch(tasks: list[Task]) -> list[str]:
    """Run a batch of tasks in a worker; their lines, in order."""
    return [run_task(t) for t in tasks]


def _worker_init(parent: int | None = None) -> None:
    # Ctrl-C reaches the whole process group: the parent alone decides what stops
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if parent is not None:
        _die_with_parent(parent)


#: prctl(2)'s option: the signal a process gets when its parent dies
PR_SET_PDEATHSIG = 1


def _die_with_parent(parent: int) -> None:
    """A worker ends when the sweep's process does, however it ends (SIGKILL included), so
    none is left blocked on the pool's pipe: PR_SET_PDEATHSIG on Linux, else a thread that
    watches the parent's pid."""
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            if libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) == 0:
                if os.getppid() != parent:  # it died before the call: no signal will come
                    os._exit(1)
                return
        except (OSError, AttributeError):
            pass
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True).start()


def _watch_parent(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(1.0)
    os._exit(1)


# -- the output file ----------------------------------------------------------------------------
def read_done(out: Path, spec: Spec) -> dict[str, str]:
    """``--resume``: the complete lines of ``out`` by task id; a truncated last line (an
    interrupted write) is cut off the file.  ConfigError for a file of another sweep."""
    by_id = {t.id for t in spec.tasks}
    try:
        raw = out.read_bytes()
    except FileNotFoundError:
        return {}
    except OSError as exc:
        raise ConfigError(f"--resume: cannot read {out}: {exc.strerror}") from None
    end = raw.rfind(b"\n") + 1
    if end < len(raw):  # the last line was cut short: drop it
        with open(out, "r+b") as f:
            f.truncate(end)
    done: dict[str, str] = {}
    for n, line in enumerate(raw[:end].decode("utf-8", "replace").splitlines(), 1):
        if not line.strip():
            continue
        try:
            obj = json.loads(line)
            tid = obj["task"]
            ok = isinstance(obj, dict) and ("result" in obj or "error" in obj)
        except (ValueError, KeyError, TypeError):
            ok = False
        if not ok:
            raise ConfigError(f"--resume: {out} line {n} is not a sweep line (a task's JSON "
                              f"object); is it this sweep's output?")
        if tid not in by_id:
            raise ConfigError(f"--resume: {out} line {n}: task {tid} is not one of this spec's "
                              f"runs (the file is another sweep's; use another --out)")
        done.setdefault(tid, line)
    return done


def _append(fd: int, line: str) -> None:
    data = (line + "\n").encode()
    while data:  # one write for a regular file; the loop is for the odd short write
        data = data[os.write(fd, data):]


def _rewrite_in_order(out: Path, spec: Spec, lines: dict[str, str]) -> int:
    """The file in task order, by an atomic replace that keeps its mode (done under the
    lock).  A line in the file that is not one of this spec's tasks (written by something
    that ignored the lock) is kept, after the spec's lines; returns how many were."""
    real = Path(os.path.realpath(out))  # a symlinked --out stays a symlink
    by_id = {t.id for t in spec.tasks}
    foreign = []
    try:
        with open(real, "rb") as f:
            for raw in f.read().decode("utf-8", "replace").splitlines():
                if raw.strip() and _line_task(raw) not in by_id:
                    foreign.append(raw)
        mode = os.stat(real).st_mode & 0o7777
    except FileNotFoundError:
        mode = 0o644
    tmp = real.with_name(f".{real.name}.tmp")
    with open(tmp, "w", encoding="utf-8") as f:
        os.fchmod(f.fileno(), mode)
        for t in spec.tasks:
            if t.id in lines:
                f.write(lines[t.id] + "\n")
        for raw in foreign:
            f.write(raw + "\n")
    os.replace(tmp, real)
    return len(foreign)


def _line_task(raw: str) -> str | None:
    try:
        obj = json.loads(raw)
        return obj.get("task") if isinstance(obj, dict) else None
    except ValueError:
        return None


class OutLock:
    """One writer per results file: an exclusive ``flock`` on ``.NAME.jsonl.lock`` beside the
    file (the file itself is replaced at the end, so it cannot carry the lock).  The OS drops
    the lock when its process dies, so a SIGKILLed sweep leaves no stale lock; the lock file
    holds the holder's PID and is removed by it on release."""

    def __init__(self, out: Path) -> None:
        self.out = out
        real = Path(os.path.realpath(out))  # two names of one file share its lock
        self.path = real.with_name(f".{real.name}.lock")
        self.fd: int | None = None

    def acquire(self) -> None:
        try:
            import fcntl
        except ImportError:  # not POSIX: no lock
            return
        while True:
            try:
                fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            except OSError as exc:
                raise ConfigError(f"--out: cannot write {self.out} (its lock file "
                                  f"{self.path}: {exc.strerror})") from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                pid = self._holder(fd)
                os.close(fd)
                raise ConfigError(f"--out: {self.out} is being written by another sweep (PID "
                                  f"{pid}; one writer per file): wait for it to end, or choose "
                                  f"another --out") from None
            try:  # the file we locked may have been released and removed meanwhile
                same = os.stat(self.path).st_ino == os.fstat(fd).st_ino
            except FileNotFoundError:
                same = False
            if same:
                break
            os.close(fd)
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        self.fd = fd

    @staticmethod
    def _holder(fd: int) -> str:
        for _ in range(20):  # the holder writes its PID just after it locks
            text = os.pread(fd, 32, 0).decode("ascii", "replace").strip()
            if text:
                return text
            time.sleep(0.05)
        return "unknown"

    def release(self) -> None:
        if self.fd is None:
            return
        try:
            os.unlink(self.path)  # while still locked: a waiter re-checks the inode
        except OSError:
            pass
        os.close(self.fd)
        self.fd = None


# -- progress -------------------------------------------------------------------------------------
class SweepProgress:
    """``rcsmflc: sweep NAME [#####.....] 120/500 runs, 2 failed, ETA 1m05s`` on stderr:
    rewritten in place on a terminal (at most 5 a second), a line every 10 s otherwise."""

    def __init__(self, name: str, total: int, done: int, stream=None) -> None:
        self.name, self.total, self.done, self.failed = name, total, done, 0
        self.start_done = done
        self.stream = stream if stream is not None else sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.every = 0.2 if self.tty else 10.0
        self.t0 = time.monotonic()
        self.last = -1e9
        self.show(force=True)

    def add(self, failed: bool) -> None:
        self.done += 1
        self.failed += failed
        self.show(force=self.done == self.total)

    def show(self, force: bool = False) -> None:
        now = time.monotonic()
        if not force and now - self.last < self.every:
            return
        self.last = now
        frac = self.done / self.total if self.total else 1.0
        bar = "#" * round(20 * frac) + "." * (20 - round(20 * frac))
        new = self.done - self.start_done
        if self.done >= self.total:
            eta = f"done in {_dur(now - self.t0)}"
        elif new:
            eta = f"ETA {_dur((now - self.t0) / new * (self.total - self.done))}"
        else:
            eta = "ETA -"
        text = (f"rcsmflc: sweep {self.name} [{bar}] {self.done}/{self.total} runs, "
                f"{self.failed} failed, {eta}")
        self.stream.write(f"\r{text}\x1b[K" if self.tty else f"{text}\n")
        self.stream.flush()

    def close(self) -> None:
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()


def _dur(s: float) -> str:
    s = int(round(s))
    return f"{s // 3600}h{s % 3600 // 60:02d}m" if s >= 3600 else (
        f"{s // 60}m{s % 60:02d}s" if s >= 60 else f"{s}s")


# -- the executors ------------------------------------------------------------------------------
def batches(tasks: list[Task], workers: int) -> list[list[Task]]:
    """Consecutive batches: about BATCHES_PER_WORKER per worker, at most MAX_BATCH tasks."""
    if not tasks:
        return []
    size = max(1, min(MAX_BATCH, math.ceil(len(tasks) / (workers * BATCHES_PER_WORKER))))
    return [tasks[i:i + size] for i in range(0, len(tasks), size)]


class SweepFailed(Exception):
    """The sweep itself failed (not a run): its one-line reason."""


class LocalPool:
    """A process pool started by spawn (never fork: MuJoCo and Rerun may be imported); each
    worker ends with this process, however it ends."""

    def __init__(self, workers: int) -> None:
        self.workers = workers
        self.ex = cf.ProcessPoolExecutor(max_workers=workers,
                                         mp_context=multiprocessing.get_context("spawn"),
                                         initializer=_worker_init, initargs=(os.getpid(),))

    def submit(self, batch):
        return self.ex.submit(run_batch, batch)

    def check(self) -> None:
        """Local workers are this process's: a dead one breaks the pool (BrokenProcessPool)."""

    def stop(self) -> None:
        """Stop at once: the running workers are terminated, the queued batches dropped."""
        procs = list((getattr(self.ex, "_processes", None) or {}).values())
        self.ex.shutdown(wait=False, cancel_futures=True)
        for p in procs:
            if p.is_alive():
                p.terminate()
        for p in procs:
            p.join(5)

    def close(self) -> None:
        self.ex.shutdown(wait=True)


def _debug() -> bool:
    return bool(os.environ.get("RCSMFLC_DEBUG"))


def probe_scheduler(address: str, timeout: float | None = None) -> None:
    """ConfigError unless a Dask scheduler answers at a ``tcp://`` ``address`` within
    ``timeout`` (default CONNECT_TIMEOUT_S).  A scheduler sends its handshake first, one small
    frame (a length, then a msgpack map with ``pickle-protocol``), so an HTTP server (silent)
    or a service that answers anything else is refused here instead of hanging distributed's
    handshake, which reads with no timeout and takes a garbage length as a size to allocate.
    Other schemes (tls://, ws://, inproc://) are left to distributed's own connect."""
    from distributed.comm.addressing import parse_address, parse_host_port

    try:
        scheme, loc = parse_address(address)
        host, port = parse_host_port(loc, 8786)
    except (ValueError, TypeError) as exc:
        raise ConfigError(f"--address: {address!r} is not a Dask address (tcp://HOST:PORT): "
                          f"{_one_line(exc)}") from None
    if scheme != "tcp":
        return
    timeout = CONNECT_TIMEOUT_S if timeout is None else timeout
    deadline = time.monotonic() + timeout
    try:
        sock = socket.create_connection((host, port), timeout=timeout)
    except OSError as exc:
        raise ConfigError(f"--address: cannot reach a Dask scheduler at {address!r}: "
                          f"{exc.strerror or _one_line(exc) or type(exc).__name__}") from None
    not_dask = f"--address: {address} is not a Dask scheduler"
    with sock:
        try:
            head = _recv_exact(sock, 8, deadline)
            (n,) = struct.unpack("Q", head)  # distributed.comm.tcp's frame length
            if not 0 < n <= 1 << 16:
                raise ConfigError(f"{not_dask} (it answered {head!r}, not a Dask handshake)")
            body = _recv_exact(sock, n, deadline)
        except TimeoutError:
            raise ConfigError(f"{not_dask} (no Dask handshake within {timeout:g} s)") from None
        except EOFError:
            raise ConfigError(f"{not_dask} (it closed the connection without a Dask "
                              f"handshake)") from None
        except OSError as exc:
            raise ConfigError(f"{not_dask} ({exc.strerror or type(exc).__name__})") from None
    if b"pickle-protocol" not in body:
        raise ConfigError(f"{not_dask} (its first message is not a Dask handshake)")


def _quiet_dask_logs() -> None:
    """Silence distributed's (and tornado's) loggers in this process: distributed gives some
    of them levels of their own, so each is set (the others inherit from the two roots)."""
    import logging

    names = [n for n in logging.root.manager.loggerDict
             if n.split(".")[0] in ("distributed", "tornado")]
    for name in {"distributed", "tornado", *names}:
        logging.getLogger(name).setLevel(logging.CRITICAL + 1)


def _recv_exact(sock: socket.socket, n: int, deadline: float) -> bytes:
    buf = b""
    while len(buf) < n:
        left = deadline - time.monotonic()
        if left <= 0:
            raise TimeoutError
        sock.settimeout(left)
        chunk = sock.recv(n - len(buf))
        if not chunk:
            raise EOFError
        buf += chunk
    return buf


class DaskPool:
    """The same batches on a running Dask cluster, through distributed's executor.  No
    worker for ``worker_timeout`` s while tasks remain, or the scheduler gone, is a
    :class:`SweepFailed`, not a wait."""

    def __init__(self, address: str, worker_timeout: float = DEFAULT_WORKER_TIMEOUT_S) -> None:
        try:
            from distributed import Client
        except ImportError:
            raise ConfigError("--address: needs Dask's distributed, which is not installed: "
                              "pip install 'rcsmflc[dask]' (and the same on the workers)") from None
        probe_scheduler(address)
        if not _debug():  # a lost cluster is our one line, not distributed's tracebacks
            _quiet_dask_logs()
        try:
            self.client = Client(address, timeout=f"{CONNECT_TIMEOUT_S}s")
        except (OSError, TimeoutError, ValueError, TypeError) as exc:
            raise ConfigError(f"--address: cannot reach a Dask scheduler at {address!r}: "
                              f"{_one_line(exc) or type(exc).__name__}") from None
        self.address = address
        self.worker_timeout = worker_timeout
        self.workers = max(1, sum(self.client.nthreads().values()))
        self.ex = self.client.get_executor(pure=False)
        self.futures: list = []
        self.no_worker_since: float | None = None
        self.last_check = -math.inf

    def submit(self, batch):
        f = self.ex.submit(run_batch, batch)
        self.futures.append(f)
        return f

    def lost(self) -> bool:
        return self.client.status != "running"

    def check(self) -> None:
        """SweepFailed if the scheduler is gone, or no worker was there for worker_timeout."""
        if self.lost():
            raise SweepFailed(f"the Dask cluster was lost (no scheduler at {self.address})")
        now = time.monotonic()
        if now - self.last_check < 1.0:
            return
        self.last_check = now
        try:
            n = self.client.scheduler_info(n_workers=0).get("n_workers", 1)
        except OSError:
            n = 1  # the scheduler's state is the next look's business
        if self.lost():
            raise SweepFailed(f"the Dask cluster was lost (no scheduler at {self.address})")
        if n:
            self.no_worker_since = None
        elif self.no_worker_since is None:
            self.no_worker_since = now
        elif now - self.no_worker_since >= self.worker_timeout:
            raise SweepFailed(f"no Dask worker for {self.worker_timeout:g} s")

    def stop(self) -> None:
        """Cancel our tasks (a task already running on a worker thread finishes there and
        is discarded); the cluster's workers are the cluster's, and stay up."""
        if not self.lost():
            for f in self.futures:
                f.cancel()
        self.client.close()

    def close(self) -> None:
        self.client.close()


def execute(pool, tasks: list[Task], on_line) -> None:
    """Run ``tasks`` on ``pool``; ``on_line(task, line)`` for each as its batch finishes;
    ``pool.check()`` between (SweepFailed when the pool cannot finish)."""
    finished: queue.SimpleQueue = queue.SimpleQueue()
    pending = {}
    for b in batches(tasks, pool.workers):
        fut = pool.submit(b)
        pending[fut] = b
        fut.add_done_callback(finished.put)
    while pending:
        try:
            fut = finished.get(timeout=POLL_S)
        except queue.Empty:
            pool.check()
            continue
        try:
            result = fut.result()
        except cf.CancelledError:
            pool.check()  # cancelled under us: the cluster was lost
            raise
        for task, line in zip(pending.pop(fut), result):
            on_line(task, line)
        if pending:
            pool.check()


# -- the summary ----------------------------------------------------------------------------------
def summarize(lines: list[dict], order: list[str]) -> dict:
    """Per controller: runs, failed, converged (count and fraction of runs: a failed run has
    not converged), settling over graded phases (median, p95, max: nearest rank over the
    completed runs; null when a run never settled, counted in ``unsettled``), the largest
    final |e| of a graded phase, and the median IAE summed over graded phases."""
    out: dict[str, dict] = {}
    for name in order + sorted({ln["controller"] for ln in lines} - set(order)):
        rows = [ln for ln in lines if ln["controller"] == name]
        if not rows:
            continue
        ok = [ln["result"] for ln in rows if "result" in ln]
        settle = [run_settling(r) for r in ok]
        conv = sum(bool(r["converged"]) for r in ok)
        fin = [p["final_abs_error"] for r in ok for p in graded(r)]
        out[name] = {
            "runs": len(rows), "failed": len(rows) - len(ok), "converged": conv,
            "converged_fraction": conv / len(rows),
            **settling_summary(settle),
            "final_abs_error_max": max(fin) if fin else None,
            "iae_median": nearest_rank([run_iae(r) for r in ok], 0.5),
        }
    return out


def worst(lines: list[dict], controller: str) -> list[dict]:
    """A controller's lines, worst first: failed, then not converged, then the slowest to
    settle (never first), then the largest IAE; ties by task order (stable)."""
    def badness(ln):
        if "error" in ln:
            return (2, 0.0, 0.0)
        r = ln["result"]
        return (0 if r["converged"] else 1, run_settling(r), run_iae(r))

    rows = [ln for ln in lines if ln["controller"] == controller]
    return sorted(rows, key=badness, reverse=True)


def _fmt(v, unit="") -> str:
    if v is None:
        return "-"
    return f"{v:.4g}{unit}"


def _settle_cell(c: dict, key: str) -> str:
    """A settling percentile of a controller's row: an unsettled run makes the upper
    percentiles it reaches "never"."""
    v = c[key]
    unsettled = c["unsettled"] > 0 and c["runs"] > c["failed"]
    return "never" if v is None and unsettled else _fmt(v)


def format_summary(data: dict) -> str:
    cols = ("controller", "runs", "failed", "converged", "settle med s", "settle p95 s",
            "settle max s", "unsettled", "final|e| max", "IAE med")
    rows = [cols]
    for name, c in data["controllers"].items():
        rows.append((name, str(c["runs"]), str(c["failed"]),
                     f"{100 * c['converged_fraction']:.1f} %",
                     _settle_cell(c, "settling_median_s"), _settle_cell(c, "settling_p95_s"),
                     _settle_cell(c, "settling_max_s"), str(c["unsettled"]),
                     _fmt(c["final_abs_error_max"]), _fmt(c["iae_median"])))
    widths = [max(len(r[i]) for r in rows) for i in range(len(cols))]
    head = (f"sweep {data['sweep']} | {data['runs']} runs, {data['failed']} failed | "
            f"lines: {data['out']}")
    return "\n".join([head] + ["  ".join(c.ljust(w) if i == 0 else c.rjust(w)
                                         for i, (c, w) in enumerate(zip(r, widths))) for r in rows])


# -- the command --------------------------------------------------------------------------------
def parse_worst(text: str | None) -> int | None:
    if text is None:
        return None
    kind, _, k = text.partition(":")
    if kind != "worst" or not k.isdigit() or not 1 <= int(k) <= MAX_WORST:
        raise ConfigError(f"--rrd: expected worst:K with K in 1..{MAX_WORST} (the K worst runs "
                          f"of each controller, re-run and recorded), got {text!r}")
    return int(k)


def default_workers() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


def main(args, check_recording=None, record_worst=None) -> int:
    """``rcsmflc sweep``: see :mod:`rcsmflc.cli` for the conventions (exit statuses).

    With ``--rrd worst:K`` the command line hands in how a recording path is checked
    (``check_recording(path)``, before anything runs) and how the worst runs are recorded
    (``record_worst(spec, lines, order, k, quiet)`` -> what was written): recordings are the
    views' business, not the sweep's."""
    k_worst = parse_worst(args.rrd)
    if args.workers is not None and args.address is not None:
        raise ConfigError("--workers: not with --address (the cluster's workers run the tasks)")
    if args.workers is not None and not 1 <= args.workers <= 1024:
        raise ConfigError(f"--workers: must be in 1..1024, got {args.workers}")
    worker_timeout = getattr(args, "worker_timeout", None)
    if worker_timeout is not None:
        if args.address is None:
            raise ConfigError("--worker-timeout: only with --address (local workers are the "
                              "sweep's own)")
        if not (math.isfinite(worker_timeout) and 0 < worker_timeout <= 86400):
            raise ConfigError(f"--worker-timeout: must be in (0, 86400] seconds, got "
                              f"{show(worker_timeout)}")
    spec = load_spec(args.spec, getattr(args, "overrides", ()), getattr(args, "limit", None))
    out = Path(args.out) if args.out else DEFAULT_OUT_DIR / f"{spec.name}.jsonl"
    if out.suffix != ".jsonl" or out.is_dir():
        raise ConfigError(f"--out: {str(out)!r} must be a file name ending in .jsonl")
    if k_worst:
        check_recording(Path("recordings") / spec.name / "worst.rrd")
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ConfigError(f"--out: cannot write {out}: {exc.strerror}") from None
    lock = OutLock(out)
    lock.acquire()  # before the file is looked at: one writer per file from here on
    try:
        return _main_locked(args, spec, out, k_worst, record_worst,
                            worker_timeout or DEFAULT_WORKER_TIMEOUT_S)
    finally:
        lock.release()


def _main_locked(args, spec: Spec, out: Path, k_worst, record_worst, worker_timeout) -> int:
    if out.exists() and not args.resume:  # an empty file too: another sweep's, just begun
        raise ConfigError(f"--out: {out} exists; --resume continues it (skips the runs done), "
                          f"or remove it / choose another --out")
    done = read_done(out, spec) if args.resume else {}
    todo = [t for t in spec.tasks if t.id not in done]
    created = not out.exists()
    try:
        fd = os.open(out, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644)
    except OSError as exc:
        raise ConfigError(f"--out: cannot write {out}: {exc.strerror}") from None
    quiet = args.json or args.quiet
    lines = dict(done)
    t0 = time.monotonic()
    pool = None
    progress = None

    def failed(reason: str) -> int:
        if progress is not None:
            progress.close()
        print(f"rcsmflc: sweep failed: {reason}: {len(lines)} of {len(spec.tasks)} runs done, "
              f"resume with --resume ({out} holds their lines)", file=sys.stderr)
        return 1

    try:
        if todo:
            try:
                pool = (DaskPool(args.address, worker_timeout) if args.address is not None
                        else LocalPool(min(args.workers or default_workers(), len(todo))))
            except ConfigError:
                if created and out.stat().st_size == 0:  # nothing written: leave no file
                    out.unlink()
                raise
            if not quiet:
                progress = SweepProgress(spec.name, len(spec.tasks), len(done))

            def on_line(task, line):
                _append(fd, line)
                lines[task.id] = line
                if progress is not None:
                    progress.add('"error":' in line and '"result":' not in line)

            execute(pool, todo, on_line)
            pool.close()
            pool = None
    except KeyboardInterrupt:
        if pool is not None:
            pool.stop()
        if progress is not None:
            progress.close()
        print(f"rcsmflc: sweep {stop_name()} after {len(lines)} of {len(spec.tasks)} "
              f"runs; {out} holds their lines (--resume continues)", file=sys.stderr)
        return stop_status()
    except ConfigError:
        raise
    except Exception as exc:  # a dead worker, a lost cluster: the lines so far are kept
        if _debug():
            import traceback

            traceback.print_exc()
        if pool is not None:
            lost = isinstance(pool, DaskPool) and pool.lost()
            try:
                pool.stop()
            except Exception:
                pass
        else:
            lost = False
        if isinstance(exc, SweepFailed):
            return failed(str(exc))
        if isinstance(exc, cf.process.BrokenProcessPool):
            return failed(f"a worker process died ({exc})")
        if lost:
            return failed(f"the Dask cluster was lost (no scheduler at {args.address})")
        return failed(f"{type(exc).__name__}: {_one_line(exc)}")
    finally:
        os.close(fd)
    if progress is not None:
        progress.close()
    kept = _rewrite_in_order(out, spec, lines)
    if kept:
        print(f"rcsmflc: warning: {out} held {kept} lines that are not this spec's runs "
              f"(written by something that ignored the lock); kept after its lines",
              file=sys.stderr)
    parsed = [json.loads(lines[t.id]) for t in spec.tasks]
    order = list(dict.fromkeys(t.controller for t in spec.tasks))
    per = summarize(parsed, order)
    data = {"sweep": spec.name, "runs": len(parsed),
            "failed": sum("error" in ln for ln in parsed), "controllers": per,
            "out": str(out), "resumed": len(done), "wall_time_s": time.monotonic() - t0}
    if k_worst:
        data["recordings"] = record_worst(spec, parsed, order, k_worst, quiet)
    if args.json:
        print(json.dumps(data))
    else:
        print(format_summary(data))
        if not args.quiet:
            extra = f", {len(done)} from the file" if done else ""
            print(f"sweep {spec.name}: {len(parsed)} runs ({data['failed']} failed{extra}) in "
                  f"{data['wall_time_s']:.1f} s; lines: {out}")
    return 0
