"""The recording's second process (:mod:`rcsmflc.views.writer`), which imports Rerun while
the run steps: the file it writes is the one this process writes, a refused write is the
same error with no file left, and a process with nothing to write ends."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pyarrow as pa
import pytest
from conftest import read_rrd

from rcsmflc.runs import scenario as scenarios
from rcsmflc.runs.runner import run
from rcsmflc.views import recording
from rcsmflc.views.targets import RecordingError
from rcsmflc.views import writer as writer_mod
from rcsmflc.views.writer import Writer

REPO = Path(__file__).resolve().parents[2]
ROVER_SHORT = ["terrain.segments.0.length_m=8", "terrain.segments.1.length_m=8",
               "terrain.segments.2.length_m=8"]
#: columns that differ between two writes of one run: a row's id and the file's start time
PER_FILE = ("rerun.controls.RowId", "RecordingInfo:start_time")

needs_two_cores = pytest.mark.skipif(
    len(os.sched_getaffinity(0)) < 2 if hasattr(os, "sched_getaffinity") else
    (os.cpu_count() or 1) < 2, reason="the writer process is started only beside a second core")


def rows(path: Path) -> dict[str, list[pa.RecordBatch]]:
    """Entity -> its chunks, the per-file columns left out."""
    return {entity: [rb.drop_columns([n for n in PER_FILE if n in rb.schema.names])
                     for rb in batches]
            for entity, batches in read_rrd(path).items()}


def same(a: dict[str, list[pa.RecordBatch]], b: dict[str, list[pa.RecordBatch]]) -> bool:
    """The same entities, each with the same chunks: the same columns and the same bytes
    (NaN included, which a value comparison would call unequal)."""
    return a.keys() == b.keys() and all(
        len(a[e]) == len(b[e]) and all(
            x.schema.names == y.schema.names and x.serialize() == y.serialize()
            for x, y in zip(a[e], b[e])) for e in a)


@pytest.fixture(scope="module")
def rover_result():
    return run(scenarios.load("rover-uphill", ROVER_SHORT), bodies=True)


@needs_two_cores
def test_the_second_process_writes_the_recording_this_process_writes(rover_result, tmp_path):
    """A rover run (its MuJoCo model pickled to the process) written by the writer holds,
    entity by entity, the same rows as the same run written here: the same series, poses,
    geoms, documents and blueprint."""
    writer = Writer.start(("mujoco",))
    assert writer is not None
    assert writer.write([rover_result], tmp_path / "beside.rrd") is True
    recording.write([rover_result], tmp_path / "here.rrd")
    beside, here = rows(tmp_path / "beside.rrd"), rows(tmp_path / "here.rrd")
    assert len(here) > 40 and same(beside, here)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["beside.rrd", "here.rrd"]


@needs_two_cores
def test_a_write_the_process_cannot_make_is_a_recording_error_and_leaves_no_file(
        rover_result, tmp_path):
    """Data Rerun rejects (one more measurement than sample times) is refused in the process
    as in this one: RecordingError naming the file, and no file or temporary file left."""
    trace = type(rover_result.trace)(**{**rover_result.trace.__dict__,
                                       "y": np.append(rover_result.trace.y, 0.0)})
    bad = type(rover_result)(rover_result.summary, trace, rover_result.scenario,
                             model=rover_result.model)
    writer = Writer.start(("mujoco",))
    with pytest.raises(RecordingError, match="cannot write the recording .*broken.rrd"):
        writer.write([bad], tmp_path / "broken.rrd")
    assert list(tmp_path.iterdir()) == []


@needs_two_cores
def test_a_writer_with_nothing_to_write_ends_at_once(tmp_path):
    """Closed without a job (the run failed), the process ends within a few seconds, saying
    it had nothing to write, and writes nothing."""
    writer = Writer.start()
    t0 = time.monotonic()
    writer.close()
    assert writer._proc.returncode == writer_mod._NOTHING
    assert time.monotonic() - t0 < 30
    assert list(tmp_path.iterdir()) == []


@needs_two_cores
def test_results_that_do_not_pickle_are_left_to_the_caller(rover_result, tmp_path):
    """A result holding something that cannot be pickled (a lambda among its attachments):
    ``write`` returns False, the process has ended, and nothing was written."""
    odd = type(rover_result)(rover_result.summary, rover_result.trace, rover_result.scenario,
                             attachments=[lambda: None])
    writer = Writer.start()
    assert writer.write([odd], tmp_path / "x.rrd") is False
    assert writer._proc.returncode == writer_mod._NOTHING
    assert list(tmp_path.iterdir()) == []


def test_one_core_writes_in_the_command(monkeypatch):
    """With one core for the command, no process is started: it could not run beside."""
    monkeypatch.setattr("rcsmflc.views.writer._cores", lambda: 1)
    assert Writer.start() is None


@needs_two_cores
@pytest.mark.parametrize("name,sets,rerun_here", [
    ("rover-uphill", ROVER_SHORT, False),
    ("welding-step", ["phases.0.duration_s=3"], True)])
def test_a_rover_command_writes_through_the_process_a_welding_one_itself(
        tmp_path, name, sets, rerun_here):
    """`rcsmflc run` with a file, in a fresh process: the recording is complete (`rerun rrd
    verify`, a row per sample read back).  A rover run's command never imports Rerun (the
    second process writes); a welding run's, tens of ms long, imports it itself (waiting for
    the process would take longer)."""
    code = ("import json, sys\nfrom rcsmflc.cli import main\n"
            f"rc = main(['run', {name!r}, *{[a for kv in sets for a in ('--set', kv)]!r}, "
            "'--rrd', 'x.rrd', '--json'])\n"
            "print(rc, any(m.split('.')[0] == 'rerun' for m in sys.modules))\n")
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True,
                         text=True, timeout=120, env={**os.environ, "PYTHONPATH": str(REPO)})
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().splitlines()[-1] == f"0 {rerun_here}"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.rrd"]
    verify = subprocess.run([str(Path(sys.executable).parent / "rerun"), "rrd", "verify",
                             str(tmp_path / "x.rrd")], capture_output=True, text=True,
                            timeout=60)
    assert verify.returncode == 0, verify.stderr
    steps = json.loads(out.stdout.splitlines()[0])["steps"]
    series = "speed/v_mps" if name.startswith("rover") else "output/y_k_per_s"
    assert sum(rb.num_rows for rb in read_rrd(tmp_path / "x.rrd")[series]) == steps


@needs_two_cores
def test_a_process_that_died_leaves_the_write_to_the_caller(rover_result, tmp_path):
    """The process killed before the results are sent (its pipe broken): ``write`` returns
    False and nothing is written (the command then writes the file itself)."""
    writer = Writer.start()
    writer._proc.kill()
    writer._proc.wait()
    assert writer.write([rover_result], tmp_path / "x.rrd") is False
    assert list(tmp_path.iterdir()) == []


@needs_two_cores
def test_a_stop_before_the_results_arrive_keeps_an_older_recording(tmp_path):
    """Ctrl-C while the results are still being sent (the process stopped as it waits for
    them): an older recording at the path is left as it was, as the command's own write
    leaves it (only a write the process completed is removed)."""
    old = tmp_path / "x.rrd"
    old.write_bytes(b"an older recording")
    writer = Writer.start()
    time.sleep(0.5)  # the process at its imports or waiting for the results
    writer._stop(old)
    # stopped, or nothing to write where its input ended before the stop was handled
    assert writer._proc.returncode in (writer_mod._STOPPED, writer_mod._NOTHING)
    assert old.read_bytes() == b"an older recording"
    assert [p.name for p in tmp_path.iterdir()] == ["x.rrd"]
