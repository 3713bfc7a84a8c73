"""Rerun recordings of runs: the time series, the RC-SMFLC's inner life, the 3-D scene.

This module holds what each plant's recording logs, the documents, the blueprint and the
writing of the file; the 3-D scene is drawn by :mod:`rcsmflc.views.recording_scene`, and both log
through the column helpers of :mod:`rcsmflc.views.rerun_columns`.

A recording is written *after* the simulation from the run's :class:`~rcsmflc.runs.runner.Trace`:
the runner gathers every sample in plain lists (cheap appends) and this module sends each
series as one column batch (``send_columns``), never one ``log`` call per sample.  Static
things (series styles, the terrain, the robot's geoms, the text documents) are logged once.

Timelines
---------
``sim_time``
    simulated time (a duration), the runner's ``t_s`` of each sample.
``step``
    the sample index k (a sequence): the physics step of the rover, the sample of the
    welding model.

Entity paths (one run)
----------------------
Rover (``plant = "rover"``; forces in N, speeds in m/s)::

    speed/v_mps                measured speed the controller saw (noise included), every step
    speed/v_true_mps           true speed (the metrics' output), every step
    speed/v_d_mps              desired speed
    error/e_mps                e = v_true - v_d (the metrics' error), every step
    force/total_n              total longitudinal force applied (after the limits)
    force/feedforward_n        (m + I_R) dv_d/dt
    force/pd_n                 -(m + I_R)(Kp e + Kd edot)
    force/adaptive_n           F_RC, the adaptive term (the selected controller)
    wheels/torque_nm           torque of each wheel (the four are equal by construction)
    wheels/saturated           1 while the motors are at their torque limit, else 0
    grade/truth                grade dz/dx under the robot (the profile, ground truth)
    grade/cross_truth          cross grade dz/dy under the robot (0 without a side slope)
    grade/implied              F_RC / (m g): the grade the adaptive term is compensating
    heading/heading_rad, heading/lateral_m
                               heading (yaw) and lateral offset from the line, per pose
    heading/rate/..., heading/torque/..., heading/rc/...
                               the heading loop's yaw rate, torque difference D (N m) and
                               RC internals (HEADING_SERIES)
    world                      view coordinates (right-handed, z up), static
    world/terrain              the ground as one Mesh3D (from the compiled model's geoms)
    world/rover/<body>         each robot body's world pose (Transform3D), 62.5 per sim s (see "Rate")
    world/rover/<body>/<geom>  the body's visible geoms (groups 0-2) in body coordinates; for
                               a URDF robot <body> is a link and <geom> one of its visuals
                               (Mesh3D from yourdfpy's trimesh scene: meshes and primitives)
    world/path                 the chassis path, one segment per pose sample
    world/line                 the straight line the heading loop holds (y = 0)

Welding (``plant = "welding"``; output in K/s, torch power in kW)::

    output/y_k_per_s, output/y_true_k_per_s, output/y_d_k_per_s, error/e_k_per_s, input/u_kw

Any discrete linear plant (``plant = "lti"``; the units are the scenario's, so the names
carry none)::

    output/y, output/y_true, output/y_d, error/e, input/u

Every plant::

    rc/bracket/universe_lo_<u>, rc/bracket/universe_hi_<u>
                               the RC-SMFLC's universe of discourse (u = n or kw; lti:
                               rc/bracket/universe_lo, without a unit); the bracket plot
                               also shows force/adaptive_n or input/u_kw (input/u)
    rc/bracket/crossings_<u>   a point at every crossing of e = 0 (value: the output then)
    rc/delta_<u>               the step Delta = width / n
    rc/sigma_<y>               the robust law's sliding variable sigma = e + H edot (output units)
    rc/state/mode              +1 increase, -1 decrease (0: a law without modes)
    rc/state/events            control events so far
    rc/state/crossings         crossings so far (of sigma = 0 robust, e = 0 faithful)
    events/crossings           a TextLog line at every crossing (output, bracket, Delta)
    events/phases              a TextLog line at the start of every phase
    events/stopped             why the run stopped early (fault, Ctrl-C, time limit), if it did
    scenario/parameters        the scenario as data (TextDocument, markdown)
    results/metrics            the run's JSON summary as tables (TextDocument, markdown)

Series marked "every step" have one row per sample (at the full rate; see "Rate").  The
others are logged where their value changes only (the samples on either side of each
change, and the two ends): the polyline through those rows is the per-step polyline and a
latest-at query at any step gives that step's value, so nothing is lost, and the
RC-SMFLC's state, which changes only at its events, costs a few hundred rows instead of one
per physics step.  A series that is
NaN throughout (e.g. the universe of a law without one) is left out, and
``rc/bracket/crossings_*`` / ``events/crossings`` exist only if there was a crossing.

An iterative-learning run (``ilc``) records its last trial.

Rate
----
A long run's series and poses are logged at a bounded rate, so a recording's size grows with
the run's simulated time, not with its step count: at most ``rate_hz`` rows per simulated
second (:data:`DEFAULT_RATE_HZ`, or the scenario's ``recording.rate_hz``; 0 = every sample),
or :data:`~rcsmflc.views.rerun_columns.FULL_ROWS` over the run if that is more.  A series
that changes too often keeps its envelope (the smallest and largest sample of each bucket of
``2 / rate_hz`` s), a change-point series that fits the rate its change points, the poses
every j-th sample; events, crossings and phase markers are logged at their samples
(:class:`~rcsmflc.views.rerun_columns.Timelines`, docs/recordings.md).

Comparison recordings (``rcsmflc compare``)
-------------------------------------------
The same paths with the controller's name as one more level: ``speed/v_true_mps/pid``,
``rc/state/mode/rcsmflc``, ``world/rover/pid/<body>/<geom>``, ``world/path/pid``; series
that do not depend on the controller (``speed/v_d_mps``, ``grade/truth``,
``output/y_d_k_per_s``) are logged once at their plain path, and the ``rc/`` series of a
law without events (PID, SMC, ...) are left out.  Every controller has one colour in every
plot.  On the rover each controller's robot and path are drawn shifted sideways by
:data:`COMPARE_LANE_M` (display only: the terrain is constant across y).

Writing
-------
:func:`write` sends a run (or several, for a comparison) to a ``.rrd`` file and/or live
viewers.  The file is first written to a hidden temporary file next to the target and
renamed when it is complete, so an interrupted write leaves no file at all, never a
truncated one; :func:`rcsmflc.views.targets.check_path` validates a target before anything runs.
"""

from __future__ import annotations

import json
import os
import uuid
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from ..runs.runner import RunResult, parameters_document
from .recording_scene import drawn_bodies, log_rover_scene
from .rerun_columns import (
    PALETTE,
    TIME,
    Timelines,
    log_document,
    log_points_series,
    log_scalar_series,
    log_series_style,
    log_text_events,
)
from .targets import APP_ID, RecordingError, Viewers

#: rows per simulated second a series or a robot's pose sends at most, by default (the
#: scenario's ``recording.rate_hz`` when it gives one; 0 = every sample)
DEFAULT_RATE_HZ = 20.0
#: lateral display offset between the robots of a rover comparison, m
COMPARE_LANE_M = 0.8
#: the 3-D view's eye and the point it looks at, in the chassis's frame, m: behind, to the
#: left of and above the robot, so the robot and the ground under it fill the view
EYE_FROM_CHASSIS_M = [-3.5, -3.0, 1.6]
LOOK_FROM_CHASSIS_M = [0.5, 0.0, 0.0]



def rate_of(result: RunResult) -> float:
    """The rate ``result``'s recording is written at: its scenario's ``recording.rate_hz``
    if it sets one, else :data:`DEFAULT_RATE_HZ` (0: every sample)."""
    rate = getattr(getattr(result.scenario, "recording", None), "rate_hz", None)
    return DEFAULT_RATE_HZ if rate is None else float(rate)


# -- what a plant's recording holds ------------------------------------------------------------
@dataclass(frozen=True)
class Series:
    """One plotted series: entity path, legend name, and whether every step is kept."""

    path: str
    name: str
    dense: bool = False
    #: same for every controller of a comparison (logged once, without the controller level)
    shared: bool = False


#: per plant: the unit suffix of its output's and input's entity names, and the units the
#: plots' titles and the crossing lines name; an lti plant's units are the scenario's own
_UNITS = {"rover": ("_mps", "_n", "m/s", "N"),
          "welding": ("_k_per_s", "_kw", "K/s", "kW"),
          "lti": ("", "", "output units", "input units")}


def _units(plant: str) -> tuple[str, str, str, str]:
    """``(y suffix, u suffix, y unit, u unit)`` of ``plant``'s entity names and labels."""
    return _UNITS[plant]


def plant_units(plant: str) -> tuple[str, str]:
    """``(y unit, u unit)`` of ``plant``, as the plots' titles name them."""
    return _UNITS[plant][2:]


def _plant_series(plant: str) -> dict[str, Series]:
    """Trace key -> series, per plant (``e`` and ``grade_implied`` are derived)."""
    ys, u, _, _ = _units(plant)
    if plant == "rover":
        table = {
            "y": Series("speed/v_mps", "v measured", dense=True),
            "y_true": Series("speed/v_true_mps", "v true", dense=True),
            "y_d": Series("speed/v_d_mps", "v desired", shared=True),
            "e": Series("error/e_mps", "e = v - v_d", dense=True),
            "u": Series("force/total_n", "F total"),
            "f_ff_n": Series("force/feedforward_n", "F feedforward"),
            "f_pd_n": Series("force/pd_n", "F PD"),
            "f_rc_n": Series("force/adaptive_n", "F_RC adaptive"),
            "torque_nm": Series("wheels/torque_nm", "torque per wheel"),
            "saturated": Series("wheels/saturated", "saturated"),
            "grade": Series("grade/truth", "grade (truth)", shared=True),
            "cross_grade": Series("grade/cross_truth", "cross grade (truth)", shared=True),
            "grade_implied": Series("grade/implied", "F_RC / (m g)"),
        }
    else:
        table = {
            "y": Series(f"output/y{ys}", "y measured", dense=True),
            "y_true": Series(f"output/y_true{ys}", "y true", dense=True),
            "y_d": Series(f"output/y_d{ys}", "y_d", shared=True),
            "e": Series(f"error/e{ys}", "e = y - y_d", dense=True),
            "u": Series(f"input/u{u}", "u"),
        }
    table.update({
        "universe_lo": Series(f"rc/bracket/universe_lo{u}", "universe lo"),
        "universe_hi": Series(f"rc/bracket/universe_hi{u}", "universe hi"),
        "delta": Series(f"rc/delta{u}", "Delta"),
        "sigma": Series(f"rc/sigma{ys}", "sigma = e + H edot"),
        "mode": Series("rc/state/mode", "mode"),
        "events": Series("rc/state/events", "events"),
        "crossings": Series("rc/state/crossings", "crossings"),
    })
    return table


def entity_paths(plant: str, rc: bool = True) -> list[str]:
    """The documented entity paths of a one-run recording of ``plant`` (RC-SMFLC: ``rc``)."""
    paths = [s.path for s in _plant_series(plant).values()]
    if rc:
        paths += [f"rc/bracket/crossings{_units(plant)[1]}", "events/crossings"]
    paths += ["events/phases", "scenario/parameters", "results/metrics"]
    if plant == "rover":
        paths += ["world", "world/terrain", "world/path", "world/line", "heading/heading_rad",
                  "heading/lateral_m"]
        # the heading loop (on by default); its RC internals only for an RC-SMFLC loop
        paths += [s.path for s in HEADING_SERIES.values()
                  if rc or not s.path.startswith("heading/rc/")]
    return paths


def _output_path(plant: str) -> str:
    """The series the RC bracket plot draws between the universe bounds."""
    return "force/adaptive_n" if plant == "rover" else f"input/u{_units(plant)[1]}"


# -- one run --------------------------------------------------------------------------------------
def _series_values(result: RunResult) -> dict[str, np.ndarray]:
    tr = result.trace
    vals = {"y": tr.y, "y_true": tr.y_true, "y_d": tr.y_d, "e": tr.y_true - tr.y_d, "u": tr.u,
            "universe_lo": tr.universe_lo, "universe_hi": tr.universe_hi, "delta": tr.delta,
            "sigma": tr.sigma,
            "mode": tr.mode, "events": tr.events, "crossings": tr.crossings}
    for key in ("f_ff_n", "f_pd_n", "f_rc_n", "torque_nm", "saturated", "grade", "cross_grade"):
        if key in tr.extra:
            vals[key] = tr.extra[key]
    if "f_rc_n" in tr.extra:
        g = 9.81 if result.model is None else float(-result.model.opt.gravity[2])
        vals["grade_implied"] = tr.extra["f_rc_n"] / (result.summary["mass_kg"] * g)
    return vals


def _crossing_steps(crossings: np.ndarray) -> np.ndarray:
    if len(crossings) == 0:
        return np.zeros(0, dtype=np.int64)
    return np.flatnonzero(np.diff(crossings, prepend=0) > 0)


def log_run(rec: rr.RecordingStream, result: RunResult, *, ctl: str | None = None,
            color_index: int = 0, lane_m: float = 0.0, shared: bool = True,
            rate_hz: float = 0.0) -> None:
    """Everything of one run; ``ctl`` adds the controller level of comparison paths.

    ``shared`` logs the controller-independent series (set-point, grade truth, terrain);
    a comparison logs them with its first run only.  ``rate_hz`` bounds the rows per
    simulated second of the series and the poses (0: every sample; see "Rate" in the
    module docstring); events, crossings and phase markers are logged at their samples.
    """
    tr = result.trace
    plant = result.summary["plant"]
    n = len(tr.t_s)
    t = tr.t_s
    table = _plant_series(plant)
    values = _series_values(result)
    suffix = f"/{ctl}" if ctl else ""
    _, u_tag, _, u_unit = _units(plant)
    index = Timelines(t, np.arange(n), rate_hz)
    event_based = bool(n and (tr.events[-1] > 0 or tr.crossings[-1] > 0))
    for key, s in table.items():
        if key not in values or n == 0:
            continue
        v = np.asarray(values[key], dtype=np.float64)
        if np.all(np.isnan(v)):
            continue  # the controller has no such state
        if ctl and s.path.startswith("rc/") and not event_based:
            continue  # compared, a law without events would only add flat lines at 0
        if s.shared and ctl:
            if not shared:
                continue
            path = s.path
            log_series_style(rec, path, s.name, [40, 40, 40])
        elif ctl:
            # one colour per controller across all plots; the legend says which
            path = s.path + suffix
            log_series_style(rec, path, f"{ctl}: {s.name}", PALETTE[color_index % len(PALETTE)])
        else:
            # a single run keeps Rerun's defaults: the legend shows the leaf name (with its
            # unit) and each series gets its own colour, at no logging cost
            path = s.path
        log_scalar_series(rec, path, index, v, s.dense)

    # crossings of e = 0: points on the bracket plot and one text line each
    cross = _crossing_steps(tr.crossings)
    if len(cross):
        out_key = "f_rc_n" if plant == "rover" else "u"
        out = values[out_key]
        color = PALETTE[color_index % len(PALETTE)] if ctl else [214, 39, 40]
        log_points_series(rec, f"rc/bracket/crossings{u_tag}{suffix}", ctl or "crossing",
                          color, index, cross, out[cross])
        texts = [f"{ctl + ': ' if ctl else ''}crossing {int(tr.crossings[k])} of e = 0: output "
                 f"{out[k]:.4g} {u_unit}, universe [{tr.universe_lo[k]:.4g}, "
                 f"{tr.universe_hi[k]:.4g}], Delta {tr.delta[k]:.4g}" for k in cross]
        log_text_events(rec, f"events/crossings{suffix}", index, cross, texts)

    # phase starts
    starts = [(p["name"], p["start_s"], p.get("grade")) for p in result.summary["phases"]]
    if starts and n and (shared or not ctl):
        ks = np.array([int(np.searchsorted(t, s0 - 1e-12)) for _, s0, _ in starts])
        ks = np.minimum(ks, n - 1)
        texts = [f"phase {nm} starts" + (f" (grade {g:+.3f})" if g is not None else "")
                 for nm, _, g in starts]
        log_text_events(rec, "events/phases", index, ks, texts)
    stopped = result.error or result.summary.get("stopped")  # a fault, or the time limit
    if stopped:
        # at the last step that made it into the trace (step 0 if none did)
        at = index if n else Timelines(np.zeros(1), np.zeros(1))
        log_text_events(rec, f"events/stopped{suffix}", at, np.array([len(at) - 1]),
                        [f"run stopped: {stopped}"], level="ERROR" if result.error else "WARN")

    if plant == "rover" and result.model is not None:
        log_rover_scene(rec, result, ctl, color_index, lane_m, shared, rate_hz)
        log_heading(rec, result, ctl, color_index, rate_hz)


#: the heading loop's series (heading trace key -> series), beside the speed loop's
HEADING_SERIES = {
    "y": Series("heading/rate/r_rad_s", "yaw rate r", dense=True),
    "y_d": Series("heading/rate/r_d_rad_s", "r_d (pure pursuit)"),
    "u": Series("heading/torque/total_nm", "D total (right - left)"),
    "d_pd_nm": Series("heading/torque/pd_nm", "D PD"),
    "d_rc_nm": Series("heading/torque/adaptive_nm", "D adaptive"),
    "universe_lo": Series("heading/rc/bracket/universe_lo_nm", "universe lo"),
    "universe_hi": Series("heading/rc/bracket/universe_hi_nm", "universe hi"),
    "delta": Series("heading/rc/delta_nm", "Delta"),
    "sigma": Series("heading/rc/sigma_rad_s", "sigma = e + H edot"),
    "mode": Series("heading/rc/state/mode", "mode"),
    "events": Series("heading/rc/state/events", "events"),
    "crossings": Series("heading/rc/state/crossings", "crossings"),
}


def log_heading(rec: rr.RecordingStream, result: RunResult, ctl: str | None = None,
                color_index: int = 0, rate_hz: float = 0.0) -> None:
    """The heading and the lateral offset (at the pose samples, with or without a heading
    loop), the heading loop's rate loop and RC internals under ``heading/``, and the straight
    line the loop holds (``world/line``)."""
    tr = result.trace
    suffix = f"/{ctl}" if ctl else ""
    ks = tr.extra["pose_step"]
    dt = float(result.model.opt.timestep)
    poses = Timelines(ks * dt, ks, rate_hz)
    for path, name, v in (("heading/heading_rad", "heading", tr.extra["heading_pose_rad"]),
                          ("heading/lateral_m", "lateral offset y", tr.extra["pose"][:, 1])):
        if ctl:
            log_series_style(rec, path + suffix, f"{ctl}: {name}",
                             PALETTE[color_index % len(PALETTE)])
        log_scalar_series(rec, path + suffix, poses, v, dense=True)
    if "line_xyz" in tr.extra and (not ctl or color_index == 0):
        rec.log("world/line", rr.LineStrips3D([tr.extra["line_xyz"]], colors=[[250, 250, 250]],
                                              radii=0.015), static=True)
    h = tr.extra.get("heading")
    if h is None or len(h.t_s) == 0:
        return
    index = Timelines(h.t_s, h.extra["step"], rate_hz)
    values = {"y": h.y, "y_d": h.y_d, "u": h.u, "d_pd_nm": h.extra["d_pd_nm"],
              "d_rc_nm": h.extra["d_rc_nm"], "universe_lo": h.universe_lo,
              "universe_hi": h.universe_hi, "delta": h.delta, "sigma": h.sigma, "mode": h.mode,
              "events": h.events, "crossings": h.crossings}
    for key, s in HEADING_SERIES.items():
        v = np.asarray(values[key], dtype=np.float64)
        if np.all(np.isnan(v)):
            continue  # the adaptive term has no such state
        if ctl:
            log_series_style(rec, s.path + suffix, f"{ctl}: {s.name}",
                             PALETTE[color_index % len(PALETTE)])
        log_scalar_series(rec, s.path + suffix, index, v, s.dense)


# -- documents ------------------------------------------------------------------------------------
_PHASE_COLS = ("start_s", "end_s", "settling_time_s", "final_abs_error", "max_abs_error", "iae",
               "ise", "itae", "overshoot", "rise_time_s", "control_tv", "events", "crossings")


def _fmt(v) -> str:
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def metrics_markdown(summaries: Sequence[dict]) -> str:
    """The final metrics of one or more runs as markdown tables."""
    lines = []
    for s in summaries:
        lines.append(f"## {s['scenario']} · {s['controller']}")
        if s.get("stopped"):
            lines.append(f"\n**Stopped early:** {s['stopped']}\n")
        run_fields = {k: v for k, v in s.items() if k not in ("phases",) and not isinstance(v, dict)}
        lines += ["", "| run | value |", "|---|---|"]
        lines += [f"| {k} | {_fmt(v)} |" for k, v in run_fields.items()]
        if s["phases"]:
            lines += ["", "| phase | " + " | ".join(_PHASE_COLS) + " |",
                      "|---" * (len(_PHASE_COLS) + 1) + "|"]
            for p in s["phases"]:
                lines.append(f"| {p['name']} | " + " | ".join(_fmt(p.get(c)) for c in _PHASE_COLS)
                             + " |")
        lines.append("")
    return "\n".join(lines)


def parameters_markdown(result: RunResult, controllers: Sequence[str] | None = None) -> str:
    """The scenario as data (after ``--set`` overrides) in a markdown document."""
    scn = result.scenario
    head = f"# {scn.name}\n\n{scn.description}\n\nplant: `{scn.plant}`, seed: {scn.seed}"
    if controllers:
        head += f", controllers compared: {', '.join(controllers)}"
    data = json.dumps(parameters_document(scn), indent=2, default=str)
    return f"{head}\n\n```json\n{data}\n```\n"


# -- blueprint ------------------------------------------------------------------------------------
def _whole_run() -> rrb.VisibleTimeRange:
    """The time range of a time-series view that shows the whole run (not a window)."""
    return rrb.VisibleTimeRange(TIME, start=rrb.TimeRangeBoundary.infinite(),
                                end=rrb.TimeRangeBoundary.infinite())


def _series(**kw) -> rrb.TimeSeriesView:
    """A time-series view of the whole run: its data range and its x axis both unbounded
    (``axis_x`` keeps the view from scrolling a window along with the time cursor)."""
    return rrb.TimeSeriesView(
        **kw, time_ranges=[_whole_run()],
        axis_x=rrb.archetypes.TimeAxis(view_range=rrb.TimeRange(
            start=rrb.TimeRangeBoundary.infinite(), end=rrb.TimeRangeBoundary.infinite())))


def blueprint(plant: str, compare: bool = False, first_ctl: str | None = None,
              chassis: str = "chassis", extra_tabs: Sequence = ()) -> rrb.Blueprint:
    """The default layout: the 3-D view (rover) beside stacked plots, documents in tabs.

    The 3-D view follows the robot body ``chassis`` (its entity name under ``world/rover``).
    Every time-series view shows the whole run.  ``extra_tabs`` (the views of a run's
    attachments, e.g. the rule surface of ``rcsmflc extract``) come first among the
    documents' tabs, the first of them open.
    """
    ys, u, y_unit, u_unit = _units(plant)
    bracket = _series(
        origin="rc/bracket", name="RC-SMFLC: output inside its universe",
        contents=["$origin/**", f"+ /{_output_path(plant)}/**"])
    rc = rrb.Vertical(
        rrb.Horizontal(bracket, _series(origin=f"rc/sigma{ys}",
                                                   name="RC-SMFLC: sigma, the predicted error"),
                       column_shares=[2, 1]),
        rrb.Horizontal(_series(origin=f"rc/delta{u}", name="RC-SMFLC: Delta"),
                       _series(origin="rc/state",
                                          name="RC-SMFLC: mode, events, crossings")),
        row_shares=[3, 2], name="RC internals")
    docs = rrb.Tabs(
        *extra_tabs,
        rrb.TextDocumentView(origin="results/metrics", name="metrics"),
        rrb.TextDocumentView(origin="scenario/parameters", name="scenario"),
        rrb.TextLogView(origin="events", name="events"),
        active_tab=0,
    )
    if plant == "rover":
        speed_contents = (["+ $origin/v_true_mps/**", "+ $origin/v_d_mps"] if compare
                          else ["$origin/**"])
        plots = rrb.Vertical(
            _series(origin="speed", name="speed (m/s)", contents=speed_contents),
            # compared, the total force alone (one line per controller); F_RC is in the
            # bracket plot
            _series(origin="force", name="total force (N)" if compare else "forces (N)",
                               contents=["+ $origin/total_n/**"] if compare else ["$origin/**"]),
            rc,
            _series(origin="grade", name="grade: truth vs F_RC / (m g)"),
            rrb.Tabs(_series(origin="error", name="error (m/s)"),
                     _series(origin="wheels", name="wheel torque (N m), saturated")),
            rrb.Tabs(_series(origin="heading", name="heading (rad), lateral offset (m)",
                             contents=["$origin/heading_rad/**", "$origin/lateral_m/**"]),
                     _series(origin="heading/rate", name="heading loop: yaw rate (rad/s)"),
                     _series(origin="heading/torque", name="heading loop: D (N m)"),
                     _series(origin="heading/rc", name="heading loop: RC internals")),
            row_shares=[2, 2, 2, 1.5, 1.5, 1.5], name="plots")
        track = (f"world/rover/{first_ctl}/{chassis}" if compare and first_ctl
                 else f"world/rover/{chassis}")
        # The view sits in the chassis's frame, so an eye fixed in it follows the robot: a
        # tracking entity alone keeps Rerun's (0.41) far default eye that frames the whole
        # terrain, and an eye position given with it stops the tracking (headless
        # screenshots of both).
        scene = rrb.Spatial3DView(
            origin=track, name="3-D scene", contents=["/world/**"],
            eye_controls=rrb.EyeControls3D(kind=rrb.Eye3DKind.Orbital, eye_up=[0.0, 0.0, 1.0],
                                           position=EYE_FROM_CHASSIS_M,
                                           look_target=LOOK_FROM_CHASSIS_M),
            overrides={"world/path/**" if compare else "world/path": rrb.VisibleTimeRanges(
                timeline=TIME, start=rrb.TimeRangeBoundary.infinite(),
                end=rrb.TimeRangeBoundary.cursor_relative())})
        layout = rrb.Horizontal(rrb.Vertical(scene, docs, row_shares=[3, 1]), plots,
                                column_shares=[1, 1])
    else:
        out_contents = ([f"+ $origin/y_true{ys}/**", f"+ $origin/y_d{ys}"] if compare
                        else ["$origin/**"])
        plots = rrb.Vertical(
            _series(origin="output", name=f"output y ({y_unit})", contents=out_contents),
            _series(origin="input", name=f"input u ({u_unit})"),
            _series(origin="error", name=f"error ({y_unit})"),
            rc, row_shares=[2, 1.5, 1, 2], name="plots")
        layout = rrb.Horizontal(plots, docs, column_shares=[2, 1])
    return rrb.Blueprint(layout, collapse_panels=False)


def _stream(name: str, recording_id: str) -> rr.RecordingStream:
    rec = rr.RecordingStream(APP_ID, recording_id=recording_id)
    rec.send_recording_name(name)
    return rec


def _log_all(rec: rr.RecordingStream, results: Sequence[RunResult], names: Sequence[str] | None,
             rate_hz: float = 0.0):
    compare = names is not None
    if compare:
        for i, (res, ctl) in enumerate(zip(results, names)):
            lane = (i - 0.5 * (len(results) - 1)) * COMPARE_LANE_M
            log_run(rec, res, ctl=ctl, color_index=i, lane_m=lane, shared=(i == 0),
                    rate_hz=rate_hz)
    else:
        log_run(rec, results[0], rate_hz=rate_hz)
    log_document(rec, "scenario/parameters", parameters_markdown(results[0], names))
    log_document(rec, "results/metrics", metrics_markdown([r.summary for r in results]))
    for item in results[0].attachments:
        item.log(rec, results[0].summary["plant"])


class LiveInterrupted(KeyboardInterrupt):
    """Ctrl-C while the recording went to a live viewer, after the file was complete."""


class LiveError(RuntimeError):
    """The web viewer could not be served (after the file, if any, was complete)."""


def write(results: Sequence[RunResult], path: Path | None, viewers: Viewers | None = None,
          names: Sequence[str] | None = None, rate_hz: float | None = None) -> Path | None:
    """Send one run (``names`` None) or a comparison to ``path`` and/or live viewers.

    ``rate_hz`` bounds the rows per simulated second of every series and of the poses
    (0: every sample); None (default): the first run's :func:`rate_of`, shared among the
    runs of a comparison (each gets ``rate / len(results)``).

    The file is written to a hidden temporary file beside ``path`` and renamed once Rerun
    has flushed and closed it; on any exception (Ctrl-C included) the temporary file is
    removed, so ``path`` is either complete or untouched (or, for a Ctrl-C in the
    microseconds between removing an older file there and the rename, absent).  Rerun runs
    in strict mode here:
    a rejected log call raises instead of leaving a silently incomplete file.  Returns
    ``path`` (None if no file was asked for).

    Raises
    ------
    RecordingError
        The file could not be written (an OS error, or Rerun rejected the data).
    LiveError
        ``--serve``'s web viewer could not be started (its port taken during the run).
    KeyboardInterrupt
        Passed on after the temporary file is removed; :class:`LiveInterrupted` if it came
        while sending to a live viewer, the file being complete then.
    """
    viewers = viewers or Viewers()
    first = results[0]
    plant = first.summary["plant"]
    title = (f"{first.summary['scenario']} · compare {', '.join(names)}" if names
             else f"{first.summary['scenario']} · {first.summary['controller']}")
    drawn = drawn_bodies(first) if first.model is not None else []
    bp = blueprint(plant, compare=names is not None, first_ctl=names[0] if names else None,
                   chassis=drawn[0][1] if drawn else "chassis",
                   extra_tabs=[item.view() for item in first.attachments])
    rid = str(uuid.uuid4())
    rate = rate_of(first) if rate_hz is None else float(rate_hz)
    if names and rate_hz is None:
        # a comparison holds one run per controller: the rate is shared among them, so a
        # recording's size stays what one run's would be (the 5000-row floor is per series)
        rate /= len(results)
    strict = rr.strict_mode()
    rr.set_strict_mode(True)
    try:
        if path is not None:
            _write_file(path, title, rid, bp, results, names, rate)
        if viewers.any:
            try:
                _send_live(viewers, title, rid, bp, results, names, rate)
            except KeyboardInterrupt:
                raise LiveInterrupted from None
    finally:
        rr.set_strict_mode(strict)
    return path


def _write_file(path: Path, title, rid, bp, results, names, rate_hz: float = 0.0) -> None:
    tmp = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        # A fresh name, created by Rerun's file sink itself (with the usual umask mode): a
        # file made first (mkstemp) and truncated by the sink gets its blocks allocated at
        # close on ext4 (auto_da_alloc), which made unlinking it later 5 ms instead of 0.8.
        tmp = str(path.parent / f".{path.name}.{uuid.uuid4().hex[:16]}.tmp")
        with _RerunLog() as log:
            failure = None
            try:
                rec = _stream(title, rid)
                # The blueprint is the file's first store, so a viewer has the default
                # layout before any data: a default does not replace a blueprint already
                # active (Rerun's docs), and a viewer that made its own while loading would
                # keep that.  Sent after the data, its building would overlap Rerun's
                # encoding, 4-5 ms (measured): not worth a layout that may not open.
                _set_sinks(rec, rr.FileSink(tmp), bp, log)
                _log_all(rec, results, names, rate_hz)
                _flush(rec, log)
                rec.disconnect()  # closes the file: footer and manifest written
            except Exception as exc:  # an OS error or rejected data: said below, in one line
                # only its text: the exception's frames hold the stream, and they go at the
                # end of this block, so the stream is dropped below, while Rerun's log is
                # still caught (a failed sink logs again when its stream is dropped)
                failure = str(exc)
            if failure is None:
                rec = None
            else:
                holder, rec = [rec], None
                _drop_bounded(holder)
        if failure is not None:
            raise RecordingError(f"cannot write the recording {path}: {log.cause() or failure}")
        log.pass_on()
        _replace(tmp, path)
        tmp = None
    except (KeyboardInterrupt, RecordingError):
        raise
    except Exception as exc:  # an OS error: say so, leave nothing
        raise RecordingError(f"cannot write the recording {path}: {exc}") from exc
    finally:
        if tmp is not None:
            try:
                os.unlink(tmp)
            except OSError:
                pass


class _RerunLog:
    """Rerun's own log lines (stderr, with colour codes) caught in a temporary file while
    the file is written: a failed write is then one ``rcsmflc:`` line, its cause taken
    from them (Rerun's exception says only "File-writer thread shut down prematurely",
    its log "No space left on device").  After a success (or a Ctrl-C) they are passed on.

    Rerun has no API for its log level and reads ``RUST_LOG`` once, at import: setting
    that would silence it for the whole process, so stderr's descriptor is redirected
    instead, for the write only (two ``dup2`` calls; nothing per sample).
    """

    text = ""

    def __enter__(self) -> _RerunLog:
        import sys
        import tempfile

        self._saved = self._file = None
        if sys.stderr is None:  # no stderr (closed): nothing to keep clean
            return self
        try:
            sys.stderr.flush()
            self._saved = os.dup(2)
            self._file = tempfile.TemporaryFile()  # in the system's temp folder
        except OSError:  # no temp file: Rerun's lines are not caught
            if self._saved is not None:
                os.close(self._saved)
                self._saved = self._file = None
            return self
        os.dup2(self._file.fileno(), 2)
        return self

    def __exit__(self, kind, *_) -> None:
        if self._saved is None:
            return
        os.dup2(self._saved, 2)
        os.close(self._saved)
        self._file.seek(0)
        self.text = self._file.read().decode("utf-8", "replace")
        self._file.close()
        self._file = None
        if kind is not None:
            self.pass_on()

    def pass_on(self) -> None:
        if self.text:
            os.write(2, self.text.encode())

    def cause(self) -> str | None:
        """The last part of the first error Rerun logged (the OS's reason, usually); while
        the write goes on, from what it has logged so far."""
        import re

        text = self.text if self._file is None else self._so_far()
        for line in re.sub(r"\x1b\[[0-9;]*m", "", text).splitlines():
            if " ERROR " in line:
                return line.rsplit(": ", 1)[-1].strip()
        return None

    def _so_far(self) -> str:
        # pread: the file's offset is shared with descriptor 2, which Rerun writes through
        fd = self._file.fileno()
        return os.pread(fd, os.fstat(fd).st_size, 0).decode("utf-8", "replace")


#: how long a stream whose file sink failed gets to shut down, s, before it is left behind
DROP_TIMEOUT_S = 2.0


def _drop_bounded(holder: list) -> None:
    """Drop the stream in ``holder`` (its only reference) within :data:`DROP_TIMEOUT_S`.

    Rerun's clean-up of a stream whose file writer died (a full disk) can wait forever
    (seen: about one failed write in five), so it runs in a daemon thread; given up on, the
    stream is left to that thread, and Rerun's at-exit shutdown, which would wait for it
    too, is unregistered so that the process can still exit.
    """
    import threading

    worker = threading.Thread(target=holder.clear, name="rcsmflc-drop-stream", daemon=True)
    worker.start()
    worker.join(DROP_TIMEOUT_S)
    if worker.is_alive():
        rr.unregister_shutdown()


#: a flush waits in slices this long, s, looking between them for an error Rerun logged
FLUSH_SLICE_S = 0.25


def _set_sinks(rec: rr.RecordingStream, sink, bp, log: _RerunLog) -> None:
    """``rec.set_sinks(sink, default_blueprint=bp)``, waited for in slices like :func:`_flush`.

    The blueprint goes to the file as the sink is set; a file writer that dies on it (a full
    disk) leaves ``set_sinks`` waiting forever on its channel (seen: 5 runs in 6 once the
    blueprint had grown), so the call runs in a daemon thread and an error Rerun logs ends
    the wait.  Given up on, the thread keeps the stream, so Rerun's at-exit shutdown, which
    would wait for it too, is unregistered.
    """
    import threading

    done = threading.Event()
    raised: list[BaseException] = []

    def call() -> None:
        try:
            rec.set_sinks(sink, default_blueprint=bp)
        except BaseException as exc:  # noqa: BLE001 - handed to the waiting thread
            raised.append(exc)
        finally:
            done.set()

    threading.Thread(target=call, name="rcsmflc-set-sinks", daemon=True).start()
    while not done.wait(FLUSH_SLICE_S):
        cause = log.cause()
        if cause is not None:
            rr.unregister_shutdown()
            raise RuntimeError(cause)
    if raised:
        raise raised[0]


def _flush(rec: rr.RecordingStream, log: _RerunLog) -> None:
    """``rec.flush()``, waited for in slices: once Rerun has logged an error, stop waiting.

    When a file sink's writer thread dies (seen: a full disk, about one write in five) a
    plain flush waits forever; between slices a signal (Ctrl-C, SIGTERM) gets in, too.
    """
    while True:
        try:
            rec.flush(timeout_sec=FLUSH_SLICE_S)
            return
        except RuntimeError as exc:
            if "timed out" not in str(exc):
                raise
        cause = log.cause()
        if cause is not None:
            raise RuntimeError(cause)


def _replace(tmp: str, path: Path) -> None:
    """Move the finished file to ``path``, removing an older recording there first.

    ``os.replace`` over an existing file costs ~4 ms more on ext4 than the unlink and the
    rename apart (its replace-by-rename heuristic starts writing the new file back at once);
    between the two there is no file at ``path``, which the contract allows (never a
    corrupt one).
    """
    try:
        os.unlink(path)
    except FileNotFoundError:
        pass
    os.replace(tmp, path)


#: how long a live viewer gets to take the whole recording, s, before it is given up on:
#: ample (a rover comparison takes under 1 s) and under the 10 s after which Rerun prints
#: a warning of its own about a slow flush
LIVE_TIMEOUT_S = 8.0


def _send_live(viewers: Viewers, title, rid, bp, results, names, rate_hz: float = 0.0) -> None:
    # A separate stream with the same recording id: a slow or missing viewer can neither
    # delay nor spoil the file, and --serve keeps its server after the file is closed.
    if viewers.serve:
        server = rr.GrpcServerSink(port=viewers.grpc_port)
        live = _stream(title, rid)
        live.set_sinks(server, default_blueprint=bp)
        _log_all(live, results, names, rate_hz)
        try:
            rr.serve_web_viewer(web_port=viewers.web_port, open_browser=False,
                                connect_to=server.uri)
        except RuntimeError as exc:  # the port was taken since targets checked it
            raise LiveError(f"--web-port: cannot serve on port {viewers.web_port}: {exc}") from None
        viewers.live = live  # the caller keeps it (and so the server) alive while serving
    if viewers.connect is not None:
        _send_bounded(viewers.connect, title, rid, bp, results, names, rate_hz)


def _send_bounded(url: str, title, rid, bp, results, names, rate_hz: float = 0.0) -> None:
    """Send to the viewer at ``url`` within :data:`LIVE_TIMEOUT_S`, else warn and give up.

    A viewer that stops reading blocks Rerun's logging (its queue is bounded), and its
    ``disconnect`` and at-exit shutdown wait for the viewer forever (``flush``'s timeout
    bounds the flush only), so the whole send runs in a daemon thread that this one waits
    for.  Given up (timeout or Ctrl-C), the thread is left blocked and Rerun's at-exit
    shutdown unregistered, so the process can still exit; the file, closed before, is
    unaffected.
    """
    import threading

    failure: list[BaseException] = []

    def send() -> None:
        try:
            live = _stream(title, rid)
            live.set_sinks(rr.GrpcSink(url), default_blueprint=bp)
            _log_all(live, results, names, rate_hz)
            live.flush(timeout_sec=LIVE_TIMEOUT_S)
            live.disconnect()
        except BaseException as exc:  # reported by the waiting thread
            failure.append(exc)

    worker = threading.Thread(target=send, name="rcsmflc-live-viewer", daemon=True)
    worker.start()
    try:
        worker.join(LIVE_TIMEOUT_S)
    except BaseException:
        rr.unregister_shutdown()
        raise
    if worker.is_alive():
        rr.unregister_shutdown()
        _warn(f"live viewer at {url} did not take the recording within {LIVE_TIMEOUT_S:g} s; "
              f"gave up on it")
    elif failure:
        _warn(f"live viewer at {url}: {failure[0]}")


def _warn(message: str) -> None:
    print(f"rcsmflc: warning: {message} (the recording file is unaffected)", flush=True,
          file=_stderr())


def _stderr():
    import sys

    return sys.stderr
