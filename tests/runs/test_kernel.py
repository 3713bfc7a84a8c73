"""The optional numba kernel of the rover's loop (rcsmflc.runs.kernel, RCSMFLC_KERNEL=numba)
gives the Python loop's results exactly; a bad RCSMFLC_KERNEL is a one-line error.

Exact comparisons are the point here: both paths run on the same machine with the same libm
in one process, and the issue asks for identical results (not close ones).
"""

from __future__ import annotations

import numpy as np
import pytest

from rcsmflc.cli import main
from rcsmflc.runs import kernel
from rcsmflc.runs import scenario as scenarios
from rcsmflc.runs.rover_run import RoverLoop
from rcsmflc.runs.runner import run

needs_numba = pytest.mark.skipif(not kernel.available(), reason="numba is not installed")

#: the side slope shortened (about 13 s, 6,600 steps): the heading loop on, and with the noise
#: two blocks of it, so the kernel meets every kind of step it hands back to Python
SIDESLOPE = ["terrain.segments.0.length_m=12", "terrain.segments.1.length_m=22",
             "terrain.segments.2.length_m=22", "noise.velocity_std=0.02"]
#: over a sharp 60 % drop at 15 m/s the rover flips (tests/runs/test_rover_run.py's case)
FLIP = ["terrain.transition_m=0", "terrain.segments.1.grade=-0.6", "speed.target_mps=15",
        "speed.ramp_s=1"]
#: what measures the machine, not the run
WALL = ("wall_time_s", "real_time_factor")


def _run(monkeypatch, mode: str, name: str, sets: list[str], **kw):
    monkeypatch.setenv(kernel.ENV, mode)
    calls: list[float] = []
    res = run(scenarios.load(name, sets), calls.append, bodies=True, **kw)
    return res, calls


def _same_trace(a, b) -> list[str]:
    """The names of the trace's columns (the heading loop's too) that differ at all."""
    bad = [f for f in ("y", "y_true", "y_d", "u", "mode", "delta", "sigma", "universe_lo",
                       "universe_hi", "events", "crossings", "phase")
           if not np.array_equal(getattr(a, f), getattr(b, f), equal_nan=True)]
    for key, col in a.extra.items():
        other = b.extra[key]
        if key == "heading":
            bad += [f"heading.{n}" for n in _same_trace(col, other)]
        elif not np.array_equal(col, other, equal_nan=True):
            bad.append(key)
    return bad + sorted(set(b.extra) ^ set(a.extra))


def _summary(res) -> dict:
    return {k: v for k, v in res.summary.items() if k not in WALL}


@needs_numba
def test_kernel_run_is_the_python_run_exactly(monkeypatch):
    """The side slope with its heading loop and speed noise (shortened): under the kernel every
    trace column (the heading loop's, the poses and every body's pose included), the summary
    and the progress calls equal the Python loop's exactly, and the kernel took most steps."""
    py, py_calls = _run(monkeypatch, "python", "rover-sideslope", SIDESLOPE)
    nb, nb_calls = _run(monkeypatch, "numba", "rover-sideslope", SIDESLOPE)
    assert _same_trace(py.trace, nb.trace) == []
    assert _summary(py) == _summary(nb)
    assert py_calls == nb_calls and len(py_calls) >= 10
    assert py.summary["steps"] > 6000
    # the same loop built as run_rover builds it: the kernel, not the Python loop, took them
    loop = RoverLoop.build(scenarios.load("rover-sideslope", SIDESLOPE), kernel=True)
    loop.advance(loop.max_steps)
    assert loop.k == py.summary["steps"]
    assert loop.kernel is not None and loop.kernel.counts()["kernel_steps"] > 0.9 * loop.k


@needs_numba
def test_kernel_fault_is_the_python_fault(monkeypatch):
    """A run that flips over (partial=True): under the kernel it stops with the same message
    at the same step, its partial trace and summary equal to the Python loop's."""
    py, _ = _run(monkeypatch, "python", "rover-uphill", FLIP, partial=True)
    nb, _ = _run(monkeypatch, "numba", "rover-uphill", FLIP, partial=True)
    assert py.error and py.error == nb.error
    assert _same_trace(py.trace, nb.trace) == []
    assert _summary(py) == _summary(nb)


def test_bad_kernel_name_is_one_line_error(monkeypatch, capsys):
    """RCSMFLC_KERNEL=fortran: `rcsmflc run` exits 2 with one line naming RCSMFLC_KERNEL and
    the allowed values, no traceback."""
    monkeypatch.setenv(kernel.ENV, "fortran")
    assert main(["run", "rover-uphill", "--no-rrd", "--json"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "RCSMFLC_KERNEL" in err and "'fortran'" in err and "python, numba" in err
