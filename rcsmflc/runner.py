"""Run a scenario: build the plant and controller, step them, compute the metrics.

The loop is the same for every plant::

    y_d, yd_rate = reference(t, position)
    u = controller.update(y, y_d, yd_rate, saturation)
    observation = plant.step(u)

Samples are appended to plain lists inside the loop (cheap) and turned into arrays once at
the end; the Rerun recording and the metrics read those arrays.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import controller as controllers
from .config import ConfigError, to_dict
from .metrics import PhaseSpan, phase_metrics
from .plant import PlantFault
from .scenario import Scenario
from .welding import WeldingPlant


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
    recording draws its geoms), None for the welding plant; ``visuals`` is what the recording
    draws instead for a URDF robot (:meth:`rcsmflc.rover.RoverPlant.visual_bodies`).
    """

    summary: dict
    trace: Trace
    scenario: Scenario
    error: str | None = None
    model: Any = None
    interrupted: bool = False
    visuals: Any = None


#: what stops a run early; with ``partial=True`` the samples so far are kept, not lost
STOPS = (KeyboardInterrupt, PlantFault, FloatingPointError)


# -- set-points ---------------------------------------------------------------------------------
def welding_reference(scn: Scenario) -> tuple[np.ndarray, list[tuple[str, int, int]], float]:
    """Set-point per sample and the phases ``(name, start, stop)`` of a welding scenario."""
    dt = scn.welding.sample_period_s
    values: list[np.ndarray] = []
    phases = []
    prev = scn.welding.y0
    k = 0
    for i, ph in enumerate(scn.phases):
        n = max(1, round(ph.duration_s / dt))
        start = prev if ph.start is None else ph.start
        values.append(start + (ph.end - start) * np.arange(1, n + 1) / n)
        phases.append((ph.name or f"phase-{i}", k, k + n))
        k += n
        prev = ph.end
    return np.concatenate(values), phases, dt


# -- the run -------------------------------------------------------------------------------------
def run(scn: Scenario, progress=None, *, partial: bool = False, bodies: bool = False) -> RunResult:
    """Run ``scn`` once (or ``trials`` times for iterative learning) and return the result.

    Parameters
    ----------
    scn : Scenario
    progress : callable, optional
        Called now and then with the fraction done (0..1).
    partial : bool
        On Ctrl-C, a plant fault or a numerical error (:data:`STOPS`), return the samples
        so far (``RunResult.error`` says why, the summary's ``"stopped"`` too) instead of
        raising, so that a recording can still show what ran.
    bodies : bool
        Rover only: also sample every body's world pose at the pose rate (the 3-D view of
        a recording); off by default because only the recording needs it.

    Raises
    ------
    ConfigError
        For bad input detected while building the plant or controller.
    """
    if scn.plant == "rover":
        from .rover_run import run_rover  # MuJoCo only needed for the rover

        return run_rover(scn, progress, partial=partial, bodies=bodies)
    return _run_welding(scn, progress, partial)


def stop_message(exc: BaseException) -> str:
    """Why a run stopped early, one line."""
    return "interrupted (Ctrl-C)" if isinstance(exc, KeyboardInterrupt) else str(exc)


def truncate(*lists: list) -> int:
    """Cut per-step lists to their common length (a Ctrl-C can land between two appends)."""
    n = min(len(v) for v in lists)
    for v in lists:
        del v[n:]
    return n


def _run_welding(scn: Scenario, progress=None, partial: bool = False) -> RunResult:
    w = scn.welding
    ref, phases, dt = welding_reference(scn)
    plant = WeldingPlant(dt, w.u_min, w.u_max, w.y0, w.noise_std)
    ctl = controllers.make(scn.controller_name, scn.controller_params(), dt, w.u_min, w.u_max,
                           _where(scn))
    # A piecewise set-point: its rate is that of the segment, not a smeared gradient.
    rate = np.diff(np.concatenate([[w.y0], ref])) / dt
    for _, a, b in phases:
        rate[a] = rate[a + 1] if b - a > 1 else 0.0
    trials = getattr(ctl, "trials", 1)
    rec = _Recorder(ctl)
    stop = None
    wall0 = time.perf_counter()
    try:
        for trial in range(trials):
            if trial:
                ctl.end_trial()
            rec = _Recorder(ctl)
            obs = plant.reset(scn.seed)
            ctl_update = ctl.update
            step = plant.step
            for k in range(len(ref)):
                r = float(ref[k])
                u = ctl_update(obs.y, r, float(rate[k]), plant.saturation)
                obs = step(u)
                rec.add(obs.y, obs.y_true, u)
    except STOPS as exc:
        if not partial:
            raise
        stop = exc
        n = truncate(*rec.cols.values())
        phases = [(name, a, min(b, n)) for name, a, b in phases if a < n]
    wall = time.perf_counter() - wall0
    trace = rec.trace(phases, dt, ref)
    spans = [PhaseSpan(name, a, b, _band(scn, trace.y_d[a:b])) for name, a, b in phases]
    summary = summarize(scn, ctl, trace, spans, dt, wall, discrete=True, plant_name="welding")
    if trials > 1:
        summary["trials"] = trials
    if stop is not None:
        summary["converged"] = False
        summary["stopped"] = stop_message(stop)
        return RunResult(summary, trace, scn, summary["stopped"],
                         interrupted=isinstance(stop, KeyboardInterrupt))
    return RunResult(summary, trace, scn)


def _where(scn: Scenario) -> str:
    name = scn.controller_name
    return "controller" if name in ("rcsmflc", "rcsmflc-faithful") else f"controller.{name}"


def _band(scn: Scenario, y_d: np.ndarray) -> float:
    m = scn.metrics
    if m.band_abs is not None:
        return m.band_abs
    return m.band_rel * max(float(np.max(np.abs(y_d))), 1e-12)


class _Recorder:
    """Per-step samples in lists (cheap appends), arrays at the end.

    Per step only what changes per step is kept (y, y_true, u and the caller's own lists);
    the controller's inspection attributes change only when its ``events`` count does (see
    :mod:`rcsmflc.controller`), so they are snapshot at those steps and forward-filled into
    per-step arrays by :meth:`trace`.  Time and set-point are given to :meth:`trace` whole.
    """

    INSPECT = ("mode", "delta", "universe_lo", "universe_hi", "events", "crossings")

    def __init__(self, ctl) -> None:
        self.cols: dict[str, list] = {"y": [], "y_true": [], "u": []}
        self._y, self._yt, self._uu = (self.cols[k].append for k in ("y", "y_true", "u"))
        self._ctl = ctl
        self._last_events = None
        self._snap_k: list[int] = []
        self._snaps: list[tuple] = []
        self._snap(0)

    def _snap(self, k: int) -> None:
        c = self._ctl
        self._last_events = c.events
        self._snap_k.append(k)
        self._snaps.append((c.mode, c.delta, c.universe_lo, c.universe_hi, c.events, c.crossings))

    def add(self, y: float, yt: float, u: float) -> None:
        self._y(y)
        self._yt(yt)
        self._uu(u)
        if self._ctl.events != self._last_events:
            self._snap(len(self.cols["y"]) - 1)

    def trace(self, phases, dt_s: float, y_d: np.ndarray, extra=None) -> Trace:
        arr = {k: np.asarray(v, dtype=float) for k, v in self.cols.items()}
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
        return Trace(**arr, phase=phase, extra=extra or {})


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


def parameters_document(scn: Scenario) -> dict:
    """The scenario as plain data (for the recording and reports)."""
    return to_dict(scn)


__all__ = ["run", "RunResult", "Trace", "ConfigError", "PlantFault", "summarize", "STOPS"]
