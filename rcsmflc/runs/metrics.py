"""Metrics, one definition used everywhere (SPEC §3).

Per phase (a set-point segment or a terrain segment, from the sample the plant enters it).
A set-point phase starts at its first sample.  A terrain phase starts where its disturbance
begins: at the first sample at which the robot's foremost ground contact (a wheel or a
caster, ``front_contact_m`` ahead of the chassis origin) is at or past the x where the
segment's grade starts to blend in (:func:`terrain_phase_starts`), not at the segment's
nominal boundary; so the blend belongs to the phase whose grade it brings in, and a phase's
last second (its final error, whether it ends in the band) is on its own constant grade.

``iae, ise, itae``
    integrals of |e|, e^2 and (t - t_phase) |e| over the phase (rectangle rule, dt per sample);
``max_abs_error``
    max |e| in the phase;
``overshoot``
    the largest excursion of the output past the set-point on the far side from where the
    phase started (output units; 0 if it never passes), i.e. ``max(-sign(e_0) e)``;
``rise_time_s``
    10 % -> 90 % of a set-point change within the phase (None when the set-point does not
    change, or the output never gets there);
``settling_time_s``
    time from the phase start after which |e| stays within the band until the phase ends;
    None unless |e| is within the band over the whole final window (the one
    ``final_abs_error`` averages): an output that cycles through the band is not settled
    because the phase happens to end while it is inside;
``final_abs_error``
    mean |e| over the phase's last second (continuous-time plants) or last 10 % of its
    samples (discrete plants);
``control_tv``
    total variation of the plant input, sum |u_k - u_{k-1}| (the chattering measure), and
    ``control_tv_per_s_last5`` the same per second over the phase's last 5 s;
``events, crossings``
    control events and crossings of e = 0 counted by the controller within the phase.

The error is ``e = y_true - y_d``: metrics judge the true output, not the noisy measurement.

Over many runs (a sweep's table and its plot, one definition for both): a run's settling is
the slowest of its judged phases (:func:`judged_phases`: the rover's after its flat first,
every other plant's all), ``inf`` if one never settles (:func:`run_settling`); the runs'
median, 95th percentile and maximum rank every completed run, one that never settled as
``+inf``, beside the count of those (:func:`settling_summary`); a run's IAE is summed over
its judged phases (:func:`run_iae`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass
class PhaseSpan:
    """Samples ``[start, stop)`` of one phase and its band (output units)."""

    name: str
    start: int
    stop: int
    band: float
    extra: dict | None = None


def terrain_phase_starts(x_m: np.ndarray, blend_starts_m) -> list[int]:
    """First sample of each terrain phase (see the module docstring).

    Parameters
    ----------
    x_m : ndarray
        The position of the robot's foremost ground contact at each sample, m
        (non-decreasing along the run).
    blend_starts_m : sequence of float
        Where each segment's grade starts to blend in, m
        (:attr:`rcsmflc.plants.terrain.GradeProfile.blend_starts_m`); the first phase starts at
        sample 0 whatever its position.

    Returns
    -------
    list of int
        One index per segment; ``len(x_m)`` for a segment the run never reached.
    """
    x = np.asarray(x_m, dtype=float)
    return [int(np.searchsorted(x, b, side="left")) if i else 0
            for i, b in enumerate(blend_starts_m)]


def phase_metrics(t_s: np.ndarray, y: np.ndarray, y_d: np.ndarray, u: np.ndarray,
                  events: np.ndarray, crossings: np.ndarray, span: PhaseSpan, dt_s: float,
                  discrete: bool) -> dict:
    """Metrics of one phase as a JSON-ready dict (see the module docstring)."""
    a, b = span.start, span.stop
    n = b - a
    t = t_s[a:b]
    e = y[a:b] - y_d[a:b]
    ae = np.abs(e)
    t0 = float(t_s[a])
    out = {
        "name": span.name,
        "start_s": t0,
        "end_s": float(t_s[b - 1]) + dt_s,
        "setpoint_start": float(y_d[a]),
        "setpoint_end": float(y_d[b - 1]),
    }
    if discrete:
        w = max(1, round(0.1 * n))
    else:
        w = max(1, min(n, round(1.0 / dt_s)))
    inside = ae <= span.band
    if inside[-w:].all():
        outside = np.flatnonzero(~inside)
        first_in = 0 if outside.size == 0 else int(outside[-1]) + 1
        out["settling_time_s"] = float(t[first_in] - t0)
    else:
        out["settling_time_s"] = None
    out["final_abs_error"] = float(np.mean(ae[-w:]))
    out["max_abs_error"] = float(np.max(ae))
    out["iae"] = float(np.sum(ae) * dt_s)
    out["ise"] = float(np.sum(e * e) * dt_s)
    out["itae"] = float(np.sum((t - t0) * ae) * dt_s)
    s0 = np.sign(e[0])
    out["overshoot"] = float(max(0.0, np.max(-s0 * e))) if s0 != 0 else float(np.max(ae))
    out["rise_time_s"] = _rise_time(t - t0, y[a:b], float(y[a]), float(y_d[b - 1]))
    du = np.abs(np.diff(u[max(a - 1, 0):b]))
    out["control_tv"] = float(np.sum(du))
    w5 = max(1, min(n, round(5.0 / dt_s)))
    out["control_tv_per_s_last5"] = float(np.sum(du[-w5:]) / (w5 * dt_s))
    before_ev = events[a - 1] if a > 0 else 0
    before_cr = crossings[a - 1] if a > 0 else 0
    out["events"] = int(events[b - 1] - before_ev)
    out["crossings"] = int(crossings[b - 1] - before_cr)
    if span.extra:
        out.update(span.extra)
    return out


def _rise_time(t: np.ndarray, y: np.ndarray, y0: float, y1: float) -> float | None:
    """10 % -> 90 % rise time of a change from ``y0`` to ``y1`` (None if no change)."""
    dy = y1 - y0
    if abs(dy) < 1e-12 * max(1.0, abs(y1)):
        return None
    frac = (y - y0) / dy
    i10 = np.flatnonzero(frac >= 0.1)
    i90 = np.flatnonzero(frac >= 0.9)
    if i10.size == 0 or i90.size == 0:
        return None
    return float(t[i90[0]] - t[i10[0]])


def rms(x: np.ndarray) -> float:
    """Root mean square of ``x``."""
    return float(np.sqrt(np.mean(np.square(x)))) if len(x) else 0.0


# -- a run's figures over many runs (a sweep's table and its plot) --------------------------------
def judged_phases(result: dict) -> list[dict]:
    """The phases a run is judged on over many runs: on the rover those after the first
    (the flat ramp-up), every phase elsewhere.  ``result`` is a run's JSON summary."""
    ph = result["phases"]
    return ph[1:] if result.get("plant") == "rover" and len(ph) > 1 else ph


def run_settling(result: dict) -> float:
    """A run's settling time over its judged phases, s: the slowest; ``inf`` if one of
    them never settles (:func:`judged_phases`)."""
    ts = [p["settling_time_s"] for p in judged_phases(result)]
    return math.inf if any(t is None for t in ts) else max(ts, default=0.0)


def run_iae(result: dict) -> float:
    """A run's IAE summed over its judged phases (units of e x s)."""
    return sum(p["iae"] for p in judged_phases(result))


def nearest_rank(values: list[float], q: float) -> float | None:
    """Nearest-rank percentile ``q`` in [0, 1] (no interpolation: exact with infinities);
    None for no values."""
    if not values:
        return None
    v = sorted(values)
    return v[max(0, math.ceil(q * len(v)) - 1)]


def _finite(x: float | None) -> float | None:
    return None if x is None or not math.isfinite(x) else x


def settling_summary(settling_s: list[float]) -> dict:
    """The settling figures of many runs, the one definition a sweep's table and its plot
    both report.

    Every completed run counts: one that never settled (:func:`run_settling` ``inf``) is
    ranked as never settling, not dropped, so the median is the median of all runs (``None``
    when it is a run that never settled: more than half of them did not), and so are the
    95th percentile and the maximum (nearest rank); ``unsettled`` counts those runs.

    Returns
    -------
    dict
        ``{"settling_median_s", "settling_p95_s", "settling_max_s", "unsettled"}``: seconds
        or None (no runs, or a run that never settled), and a count.
    """
    return {
        "settling_median_s": _finite(nearest_rank(settling_s, 0.5)),
        "settling_p95_s": _finite(nearest_rank(settling_s, 0.95)),
        "settling_max_s": _finite(nearest_rank(settling_s, 1.0)),
        "unsettled": sum(math.isinf(s) for s in settling_s),
    }
