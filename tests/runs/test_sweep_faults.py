"""rcsmflc sweep under the faults of issue 27, on real processes (the sweep as its own
command) and a real Dask cluster: two writers on one file, a cluster whose workers or
scheduler go away, an address that is not a Dask scheduler, the main process SIGKILLed.  Each
results file is checked line by line against a clean run of the same spec."""

from __future__ import annotations

import contextlib
import io
import json
import os
import socket
import stat
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from conftest import strip_wall_clock

from rcsmflc import cli
from rcsmflc.runs import sweep

# 12 welding runs of ~0.2 s each, one a batch: a sweep of 2-3 s, long enough to be hit mid-way
SLOW_SPEC = """
scenario = "welding-step"
controllers = ["rcsmflc", "pid"]
seeds = 6
[grid]
"phases.0.duration_s" = [300.0]
"""
OTHER_SPEC = 'scenario = "welding-step"\ncontrollers = ["pid"]\nseeds = [40, 41]\n'
COMMAND = [sys.executable, "-c", "import sys; from rcsmflc.cli import main; sys.exit(main())"]


@pytest.fixture(scope="module")
def clean(tmp_path_factory):
    """The slow spec run cleanly: (spec path, its lines in order, stripped)."""
    tmp = tmp_path_factory.mktemp("clean")
    spec = tmp / "slow.toml"
    spec.write_text(SLOW_SPEC)
    (tmp / "other.toml").write_text(OTHER_SPEC)
    out = tmp / "clean.jsonl"
    with contextlib.redirect_stdout(io.StringIO()):
        assert cli.main(["sweep", str(spec), "--out", str(out), "--workers", "2", "--quiet"]) == 0
    lines = [strip_wall_clock(json.loads(x)) for x in out.read_text().splitlines()]
    assert len(lines) == 12 and all("result" in ln for ln in lines), lines
    return spec, lines


def _check(out: Path, clean, complete: bool = True) -> int:
    """Every line of ``out`` is the clean run's line of its task; all of them, in order, if
    ``complete``.  Returns the number of lines."""
    by_task = {ln["task"]: ln for ln in clean[1]}
    got = [strip_wall_clock(json.loads(x)) for x in out.read_text().splitlines()]
    for ln in got:
        assert ln == by_task[ln["task"]]
    assert len({ln["task"] for ln in got}) == len(got)
    if complete:
        assert got == clean[1]
    return len(got)


def _start(spec, out, *extra) -> subprocess.Popen:
    return subprocess.Popen([*COMMAND, "sweep", str(spec), "--out", str(out), "--json", *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_for(cond, what: str, timeout: float = 120.0) -> None:
    end = time.monotonic() + timeout
    while not cond():
        assert time.monotonic() < end, f"timed out waiting for {what}"
        time.sleep(0.02)


def _has_lines(out: Path) -> bool:
    return out.exists() and out.read_bytes().count(b"\n") >= 1


def _sweep_here(*argv) -> tuple[int, str]:
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        status = cli.main(["sweep", *map(str, argv)])
    return status, err.getvalue().strip()


def _one_line(err: str) -> str:
    assert "\n" not in err and "Traceback" not in err, err
    return err


# -- one writer per file --------------------------------------------------------------------
def test_a_second_writer_is_refused_while_the_first_runs(tmp_path, clean):
    spec, other = clean[0], clean[0].with_name("other.toml")
    out = tmp_path / "s.jsonl"
    lock = tmp_path / ".s.jsonl.lock"
    first = _start(spec, out, "--workers", "2")
    _wait_for(lambda: lock.exists() and lock.read_text().strip(), "the first sweep's lock")
    # another spec, the same spec (its file still empty, as in its first seconds), --resume
    for argv in ((other,), (spec,), (spec, "--resume")):
        status, err = _sweep_here(*argv, "--out", out)
        assert status == 2, err
        assert f"--out: {out} is being written by another sweep (PID {first.pid}" in _one_line(err)
    # a writer that ignores the lock (an old version, `>>`): its line is not dropped
    _wait_for(lambda: _has_lines(out), "the first line")
    foreign = '{"task": "0123456789abcdef", "error": "from elsewhere"}'
    with open(out, "a") as f:
        f.write(foreign + "\n")
    assert first.wait(120) == 0, first.stderr.read()
    assert "held 1 lines that are not this spec's runs" in first.stderr.read()
    assert out.read_text().splitlines()[-1] == foreign
    out.write_text("".join(out.read_text().splitlines(keepends=True)[:-1]))
    assert _check(out, clean) == 12
    assert not lock.exists()
    # afterwards, another spec on the finished file: refused before any run, file untouched
    before = out.read_bytes()
    status, err = _sweep_here(other, "--out", out, "--resume")
    assert status == 2 and "is not one of this spec's runs" in _one_line(err)
    status, err = _sweep_here(other, "--out", out)
    assert status == 2 and f"--out: {out} exists" in _one_line(err)
    assert out.read_bytes() == before


def test_the_same_spec_twice_at_once(tmp_path, clean):
    out = tmp_path / "s.jsonl"
    a, b = (_start(clean[0], out, "--workers", "1") for _ in range(2))
    ends = [(p.wait(120), p.stderr.read()) for p in (a, b)]
    assert sorted(s for s, _ in ends) == [0, 2], ends
    err = next(e for s, e in ends if s == 2).strip()
    assert f"--out: {out}" in _one_line(err)
    assert "is being written by another sweep" in err or "exists" in err
    _check(out, clean)


def test_an_empty_file_counts_as_existing(tmp_path, clean):
    out = tmp_path / "s.jsonl"
    out.write_text("")
    status, err = _sweep_here(clean[0], "--out", out)
    assert status == 2 and f"--out: {out} exists; --resume" in _one_line(err)


def test_the_rewrite_keeps_the_file_mode(tmp_path, clean):
    modes = [0o604] + ([0o444] if os.geteuid() == 0 else [])  # 444 is writable by root only
    for mode in modes:
        out = tmp_path / f"m{mode:o}.jsonl"
        # the clean file but its last line: one run to do
        out.write_text("".join(json.dumps(ln) + "\n" for ln in clean[1][:-1]))
        out.chmod(mode)
        status, err = _sweep_here(clean[0], "--out", out, "--resume", "--workers", "1")
        assert status == 0, err
        assert stat.S_IMODE(out.stat().st_mode) == mode
        _check(out, clean)


# -- Dask: a cluster that goes away, an address that is not one -----------------------------
def _dask_worker(address: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", address,
                             "--nthreads", "1", "--no-nanny", "--no-dashboard"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def _resume_locally(spec, out, clean) -> None:
    status, err = _sweep_here(spec, "--out", out, "--resume", "--workers", "2")
    assert status == 0, err
    _check(out, clean)


def _failed_line(err: str, reason: str, out: Path) -> None:
    assert err.startswith(f"rcsmflc: sweep failed: {reason}: "), err
    n = _one_line(err).removeprefix(f"rcsmflc: sweep failed: {reason}: ").split(" of ")[0]
    assert f": {n} of 12 runs done, resume with --resume ({out} holds their lines)" in err
    assert int(n) == out.read_text().count("\n")


def test_every_dask_worker_killed(tmp_path, clean):
    distributed = pytest.importorskip("distributed")
    out = tmp_path / "d.jsonl"
    with distributed.LocalCluster(n_workers=0, processes=True, dashboard_address=None) as cluster:
        workers = [_dask_worker(cluster.scheduler_address) for _ in range(2)]
        try:
            with distributed.Client(cluster) as client:
                client.wait_for_workers(2, timeout=60)
            sw = _start(clean[0], out, "--address", cluster.scheduler_address,
                        "--worker-timeout", "2")
            _wait_for(lambda: _has_lines(out), "the first line")
        finally:
            for w in workers:
                w.kill()
                w.wait()
        assert sw.wait(120) == 1
        _failed_line(sw.stderr.read().strip(), "no Dask worker for 2 s", out)
    assert 1 <= _check(out, clean, complete=False) < 12
    _resume_locally(clean[0], out, clean)


def test_the_dask_scheduler_killed(tmp_path, clean):
    pytest.importorskip("distributed")
    info = tmp_path / "scheduler.json"
    sched = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host",
                              "127.0.0.1", "--port", "0", "--no-dashboard", "--scheduler-file",
                              str(info)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    worker = None
    out = tmp_path / "d.jsonl"
    try:
        _wait_for(lambda: info.exists() and info.read_text().strip().endswith("}"), "the scheduler")
        address = json.loads(info.read_text())["address"]
        worker = _dask_worker(address)
        sw = _start(clean[0], out, "--address", address)
        _wait_for(lambda: _has_lines(out), "the first line")
        sched.kill()
        assert sw.wait(120) == 1
        _failed_line(sw.stderr.read().strip(),
                     f"the Dask cluster was lost (no scheduler at {address})", out)
    finally:
        for p in (sched, worker):
            if p is not None:
                p.kill()
                p.wait()
    assert 1 <= _check(out, clean, complete=False) < 12
    _resume_locally(clean[0], out, clean)


@contextlib.contextmanager
def _server(answer: bytes | None):
    """A TCP service on localhost: it sends ``answer`` to each connection and keeps it open
    (None: silent, as an HTTP server is until it has a request)."""
    srv = socket.create_server(("127.0.0.1", 0))
    conns = []

    def serve():
        while True:
            try:
                c, _ = srv.accept()
            except OSError:
                return
            conns.append(c)
            if answer:
                c.sendall(answer)

    threading.Thread(target=serve, daemon=True).start()
    try:
        yield f"tcp://127.0.0.1:{srv.getsockname()[1]}"
    finally:
        srv.close()
        for c in conns:
            c.close()


@pytest.mark.parametrize("answer,why", [
    (None, "no Dask handshake within 1 s"),                        # an HTTP server
    (b"HTTP/1.1 400 Bad Request\r\n\r\n", "it answered"),          # read as a 5.2e18-byte frame
    (b"\x05" + bytes(7) + b"hello", "its first message is not a Dask handshake"),
], ids=["silent-http", "garbage", "small-frame"])
def test_not_a_dask_scheduler_is_exit_2(tmp_path, clean, monkeypatch, answer, why):
    pytest.importorskip("distributed")
    monkeypatch.setattr(sweep, "CONNECT_TIMEOUT_S", 1.0)
    out = tmp_path / "d.jsonl"
    result = []
    with _server(answer) as address:
        t = threading.Thread(target=lambda: result.append(
            _sweep_here(clean[0], "--out", out, "--address", address)), daemon=True)
        t.start()
        t.join(60)
        assert not t.is_alive(), "the sweep hangs"
    status, err = result[0]
    assert status == 2
    assert _one_line(err).startswith(f"rcsmflc: error: --address: {address} is not a Dask "
                                     f"scheduler ({why}"), err
    assert not out.exists()


# -- no orphans ---------------------------------------------------------------------------
def _children() -> dict[int, int]:
    kids = {}
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                fields = (d / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if fields[0] != "Z":
                kids[int(d.name)] = int(fields[1])
    return kids


def _descendants(pid: int) -> set[int]:
    tree = _children()
    found, new = set(), {pid}
    while new:
        new = {c for c, p in tree.items() if p in new} - found
        found |= new
    return found


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_sigkill_of_the_sweep_leaves_no_worker(tmp_path, clean):
    out = tmp_path / "s.jsonl"
    sw = _start(clean[0], out, "--workers", "2")
    _wait_for(lambda: _has_lines(out), "the first line")
    kids = _descendants(sw.pid)
    assert len(kids) >= 2  # the workers (and multiprocessing's resource tracker)
    sw.kill()
    sw.wait()
    _wait_for(lambda: not kids & set(_children()), "the workers to exit", timeout=30)
    assert 1 <= _check(out, clean, complete=False) < 12
    _resume_locally(clean[0], out, clean)
