"""Run a scenario: build the plant and controller, step them, compute the metrics.

The loop is the same for every plant::

    y_d, yd_rate = reference(t, position)
    u = controller.update(y, y_d, yd_rate, saturation)
    observation = plant.step(u)

Samples are appended to plain lists inside the loop (cheap) and turned into arrays once at
the end; the Rerun recording and the metrics read those arrays.
"""

from __future__ import annotations

import time

import numpy as np

from ..config import ConfigError, to_dict
from ..control import base as controllers
from ..plants.base import PlantFault
from ..plants.lti import LTIPlant
from ..plants.welding import WeldingPlant
from . import laws
from .metrics import PhaseSpan
from .scenario import Scenario
from .trace import STOPS, Recorder, RunResult, Trace, no_gc, stop_message, summarize


def phase_reference(scn: Scenario) -> tuple[np.ndarray, list[tuple[str, int, int]], float]:
    """Set-point per sample, the phases ``(name, start, stop)`` and the sample period (s)
    of a scenario of a discrete plant (welding, lti): a ramp from its start (default: the
    previous phase's end) to its end, or a sine from the phase's start time."""
    dt = scn.plant_section.sample_period_s
    values: list[np.ndarray] = []
    phases = []
    prev = scn.plant_section.y0
    k = 0
    for i, (ph, n) in enumerate(zip(scn.phases, scn.phase_samples())):
        if ph.kind == "sine":
            t = dt * np.arange(1, n + 1)
            values.append(ph.offset + ph.amplitude * np.sin(2.0 * np.pi / ph.period_s * t))
        else:
            start = prev if ph.start is None else ph.start
            values.append(start + (ph.end - start) * np.arange(1, n + 1) / n)
        phases.append((ph.name or f"phase-{i}", k, k + n))
        k += n
        prev = float(values[-1][-1]) if ph.kind == "sine" else ph.end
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
    laws.check(scn)
    if scn.plant == "rover":
        from .rover_run import run_rover  # MuJoCo only needed for the rover

        return run_rover(scn, progress, partial=partial, bodies=bodies)
    return _run_discrete(scn, progress, partial)


def discrete_plant(scn: Scenario) -> LTIPlant:
    """The plant of a welding or lti scenario (the welding plant: the paper's coefficients)."""
    w = scn.plant_section
    if scn.plant == "welding":
        return WeldingPlant(w.sample_period_s, w.u_min, w.u_max, w.y0, w.noise_std)
    return LTIPlant(w.num, w.den, w.sample_period_s, w.u_min, w.u_max, w.y0, w.noise_std,
                    w.allow_unstable)


def discrete_controller(scn: Scenario, plant: LTIPlant, dt: float):
    """The scenario's law on a discrete plant, with a bumpless start: it takes over the plant
    at rest from the input holding it."""
    w = scn.plant_section
    return controllers.make(scn.controller_name, laws.params_of(scn), dt, w.u_min, w.u_max,
                            laws.where(scn.controller_name), u_initial=plant.u_initial)


def reference_rate(scn: Scenario, ref: np.ndarray, phases, dt: float) -> np.ndarray:
    """The set-point's rate at each sample of :func:`phase_reference`'s ``ref``: a piecewise
    set-point's is that of its segment, not a smeared gradient."""
    rate = np.diff(np.concatenate([[scn.plant_section.y0], ref])) / dt
    for _, a, b in phases:
        rate[a] = rate[a + 1] if b - a > 1 else 0.0
    return rate


def _run_discrete(scn: Scenario, progress=None, partial: bool = False) -> RunResult:
    ref, phases, dt = phase_reference(scn)
    plant = discrete_plant(scn)
    ctl = discrete_controller(scn, plant, dt)
    rate = reference_rate(scn, ref, phases, dt)
    trials = getattr(ctl, "trials", 1)
    rec = Recorder(ctl)
    stop = None
    wall0 = time.perf_counter()
    with no_gc():
        try:
            for trial in range(trials):
                if trial:
                    ctl.end_trial()
                rec = Recorder(ctl)
                obs = plant.reset(scn.seed)
                ctl_update, step = ctl.update, plant.step
                add, last_events = rec.rows.append, rec.last_events
                for k in range(len(ref)):
                    u = ctl_update(obs.y, float(ref[k]), float(rate[k]), plant.saturation)
                    obs = step(u)
                    add((obs.y, obs.y_true, u))
                    if ctl.events != last_events:
                        last_events = rec.snap(k)
        except STOPS as exc:
            if not partial:
                raise
            stop = exc
            n = len(rec.rows)
            phases = [(name, a, min(b, n)) for name, a, b in phases if a < n]
    wall = time.perf_counter() - wall0
    trace = rec.trace(phases, dt, ref)
    spans = [PhaseSpan(name, a, b, _band(scn, trace.y_d[a:b])) for name, a, b in phases]
    summary = summarize(scn, ctl, trace, spans, dt, wall, discrete=True, plant_name=scn.plant)
    if trials > 1:
        summary["trials"] = trials
    if stop is not None:
        summary["converged"] = False
        summary["stopped"] = stop_message(stop)
        return RunResult(summary, trace, scn, summary["stopped"],
                         interrupted=isinstance(stop, KeyboardInterrupt))
    return RunResult(summary, trace, scn)


def _band(scn: Scenario, y_d: np.ndarray) -> float:
    m = scn.metrics
    if m.band_abs is not None:
        return m.band_abs
    return m.band_rel * max(float(np.max(np.abs(y_d))), 1e-12)


def parameters_document(scn: Scenario) -> dict:
    """The scenario as plain data (for the recording and reports)."""
    return to_dict(scn)


__all__ = ["run", "RunResult", "Trace", "ConfigError", "PlantFault", "summarize", "STOPS"]
