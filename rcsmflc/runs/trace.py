"""What a run gives: the per-sample :class:`Trace`, the :class:`RunResult`, the rows the
stepping loops record (:class:`Recorder`) and the JSON summary (:func:`summarize`).

Shared by the discrete plants' loop (:mod:`rcsmflc.runs.runner`) and the rover's
(:mod:`rcsmflc.runs.rover_run`), which import it and not each other.
"""

from __future__ import annotations

import gc
import itertools
import math
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..plants.base import PlantFault, Terminated
from .metrics import PhaseSpan, phase_metrics
from .scenario import Scenario


@dataclass
class Trace:
    """Per-sample series of a run (SI units, output units of the plant)."""

    t_s: np.ndarray
    y: np.ndarray
    y_true: np.ndarray
    y_d: np.ndarray
    u: np.ndarray
    mode: np.ndarray
    delta: np.ndarray
    sigma: np.ndarray
    universe_lo: np.ndarray
    universe_hi: np.ndarray
    events: np.ndarray
    crossings: np.ndarray
    phase: np.ndarray
    extra: dict[str, np.ndarray] = field(default_factory=dict)


@dataclass
class RunResult:
    """A finished (or stopped) run: the JSON summary and the trace.

    ``error`` is None for a run that ran to its end; with ``run(..., partial=True)`` it holds
    why the run stopped early (``interrupted`` is True for Ctrl-C) and the trace holds the
    samples up to there.  ``model`` is the compiled ``mujoco.MjModel`` of a rover run (the
    recording draws its geoms), None for the discrete plants (welding, lti); ``visuals`` is what the recording
    draws instead for a URDF robot (:meth:`rcsmflc.plants.rover.RoverPlant.visual_bodies`).
    ``attachments`` are more things its recording shows, each with ``log(rec, plant)`` and
    ``view()`` (a blueprint tab): the rule surface of ``rcsmflc extract``
    (:class:`rcsmflc.views.rule_surface.RuleSurface`).
    """

    summary: dict
    trace: Trace
    scenario: Scenario
    error: str | None = None
    model: Any = None
    interrupted: bool = False
    visuals: Any = None
    attachments: list = field(default_factory=list)


#: what stops a run early; with ``partial=True`` the samples so far are kept, not lost
STOPS = (KeyboardInterrupt, PlantFault, FloatingPointError)


# -- set-points ---------------------------------------------------------------------------------
@contextmanager
def no_gc():
    """Cyclic garbage collection off for a stepping loop (restored after).

    The loop appends a row per step and makes no reference cycles, so a collection there
    finds nothing; but the rows count toward the collector's thresholds, and the full
    collection they trigger walks every object of the process (dm_control's, numpy's):
    tens of milliseconds, measured as a 10-25 % slower rover run when it hit.
    """
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def stop_message(exc: BaseException) -> str:
    """Why a run stopped early, one line."""
    if isinstance(exc, Terminated):
        return "terminated (SIGTERM)"
    return "interrupted (Ctrl-C)" if isinstance(exc, KeyboardInterrupt) else str(exc)


class Recorder:
    """Per-step samples as rows (one append per step), arrays at the end.

    A row holds what changes every step: ``(y, y_true, u)`` and then the caller's own
    ``columns`` (the rover adds forces and position).  The controller's inspection
    attributes change only when its ``events`` count does (see :mod:`rcsmflc.control.base`),
    so the loop calls :meth:`snap` only at those steps, and :meth:`trace` forward-fills the
    snapshots into per-step arrays; time and set-point are given to :meth:`trace` whole.
    The loop reads like this (bound names, because it runs once per physics step)::

        add, last_events = rec.rows.append, rec.last_events
        for k ...:
            add((y, y_true, u, ...))
            if ctl.events != last_events:
                last_events = rec.snap(k)

    A compiled loop (:mod:`rcsmflc.runs.kernel`) hands its rows over as whole arrays
    (:meth:`add_block`); ``rows`` then holds a ``None`` for each of their rows, so its length
    is still the number of rows.
    """

    INSPECT = ("mode", "delta", "sigma", "universe_lo", "universe_hi", "events", "crossings")
    COLUMNS = ("y", "y_true", "u")

    def __init__(self, ctl, columns: tuple[str, ...] = ()) -> None:
        self.columns = self.COLUMNS + tuple(columns)
        self.rows: list[tuple | None] = []
        self._blocks: list[tuple[int, np.ndarray]] = []  # (the row it starts at, its rows)
        self._ctl = ctl
        self._snap_k: list[int] = []
        self._snaps: list[tuple] = []
        self.last_events = self.snap(0)

    def snap(self, k: int) -> int:
        """Snapshot the controller's inspection attributes as of step ``k``; returns its
        ``events`` count."""
        c = self._ctl
        self._snap_k.append(k)
        self._snaps.append((c.mode, c.delta, c.sigma, c.universe_lo, c.universe_hi, c.events,
                            c.crossings))
        return c.events

    def add_block(self, block: np.ndarray) -> None:
        """Rows after those so far, as one array (one row per step, :attr:`columns` wide,
        copied): converting a compiled loop's 4096 rows to tuples cost 1.6 ms, a block's
        copy 20 us."""
        self._blocks.append((len(self.rows), block.copy()))
        self.rows.extend(itertools.repeat(None, len(block)))

    def columns_as_arrays(self) -> dict[str, np.ndarray]:
        """The rows so far as one float array per column."""
        rows, n, w = self.rows, len(self.rows), len(self.columns)
        table = np.empty((n, w))
        start = 0
        for at, block in (*self._blocks, (n, table[:0])):  # the last: the tuples after them
            if at > start:  # the tuples before this block
                table[start:at] = np.fromiter(
                    itertools.chain.from_iterable(itertools.islice(rows, start, at)),
                    dtype=float, count=(at - start) * w).reshape(-1, w)
            table[at:at + len(block)] = block
            start = at + len(block)
        return {name: table[:, j].copy() for j, name in enumerate(self.columns)}

    def trace(self, phases, dt_s: float, y_d: np.ndarray, extra=None,
              cols: dict[str, np.ndarray] | None = None) -> Trace:
        """The run's :class:`Trace`; ``cols`` = :meth:`columns_as_arrays` if already made.
        The caller's own columns go to ``extra`` unless ``extra`` has them already."""
        cols = self.columns_as_arrays() if cols is None else cols
        arr = {k: cols[k] for k in self.COLUMNS}
        extra = dict(extra or {})
        for k in self.columns[len(self.COLUMNS):]:
            extra.setdefault(k, cols[k])
        n = len(arr["y"])
        arr["t_s"] = np.arange(n) * dt_s
        arr["y_d"] = np.asarray(y_d, dtype=float)[:n]
        ks = np.asarray(self._snap_k, dtype=np.int64)
        keep = ks < n
        rows = [r for r, ok in zip(self._snaps, keep) if ok]
        idx = np.searchsorted(ks[keep], np.arange(n), side="right") - 1
        for j, name in enumerate(self.INSPECT):
            col = np.asarray([r[j] for r in rows], dtype=float)
            arr[name] = col[idx] if n else col[:0]
        for k in ("mode", "events", "crossings"):
            arr[k] = arr[k].astype(np.int64)
        phase = np.zeros(n, dtype=np.int64)
        for i, (_, a, b) in enumerate(phases):
            phase[a:b] = i
        return Trace(**arr, phase=phase, extra=extra)


def summarize(scn: Scenario, ctl, trace: Trace, spans: list[PhaseSpan], dt: float, wall: float,
              discrete: bool, plant_name: str, **run_fields) -> dict:
    """The run's JSON object (the schema of the CLI's ``--json``)."""
    phases = [phase_metrics(trace.t_s, trace.y_true, trace.y_d, trace.u, trace.events,
                            trace.crossings, s, dt, discrete) for s in spans]
    steps = len(trace.t_s)
    sim = steps * dt
    summary = {
        "scenario": scn.name,
        "plant": plant_name,
        "controller": scn.controller_name,
        "seed": scn.seed,
        "steps": steps,
        "sim_time_s": sim,
        "wall_time_s": wall,
        "real_time_factor": sim / wall if wall > 0 else math.inf,
        "converged": all(p["settling_time_s"] is not None for p in phases),
        "held_nonfinite_measurements": int(ctl.held_nonfinite),
        "phases": phases,
    }
    summary.update(run_fields)
    return summary
