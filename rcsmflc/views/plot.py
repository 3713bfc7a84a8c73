"""``rcsmflc plot``: a scenario run (no recording) or a sweep's results, drawn with matplotlib.

```
rcsmflc plot SCENARIO [--controllers A,B] [--set K=V ...] [--seed N] [--robot PATH]
                      [--out FILE.png|FILE.svg]
rcsmflc plot --sweep RESULTS.jsonl [--out FILE.png|FILE.svg]
```

matplotlib is the optional extra ``[plots]`` and is imported only here, with the Agg backend
(no display needed).  Bad input (an unknown scenario or controller, an ``--out`` that does not
end in ``.png`` or ``.svg``, an unwritable folder, an unreadable sweep file) is a
:class:`~rcsmflc.config.ConfigError`: exit 2, one line, no file written.  The figure is drawn
to a hidden temporary file beside ``--out`` and renamed when complete.

Every figure is :data:`FIGSIZE_IN` inches at :data:`DPI` dots per inch: a PNG of
:data:`PNG_SIZE_PX` pixels, an SVG of :data:`SVG_SIZE_PT` points.
"""

from __future__ import annotations

import json
import math
import os
import uuid
from pathlib import Path

import numpy as np

from ..config import ConfigError
from ..runs import metrics

#: figure size, inches (width, height), and resolution of a PNG
FIGSIZE_IN = (12.0, 9.0)
DPI = 100
PNG_SIZE_PX = (int(FIGSIZE_IN[0] * DPI), int(FIGSIZE_IN[1] * DPI))
SVG_SIZE_PT = (FIGSIZE_IN[0] * 72, FIGSIZE_IN[1] * 72)
#: the controllers drawn when --controllers is not given: the paper's law against the PI
DEFAULT_CONTROLLERS = ("rcsmflc", "pid")
SUFFIXES = (".png", ".svg")
INSTALL_HINT = "pip install 'rcsmflc[plots]' (or: pip install matplotlib)"
#: one colour per controller, the same in every figure
COLORS = {"rcsmflc": "#1f77b4", "pid": "#ff7f0e", "rcsmflc-faithful": "#d62728",
          "smc": "#9467bd", "smc-bl": "#8c564b", "diagonal-flc": "#e377c2", "smflc": "#7f7f7f",
          "ilc": "#bcbd22", "none": "#17becf"}
_SPARE = ("#2ca02c", "#aec7e8", "#ffbb78", "#98df8a", "#ff9896")
G = 9.81
#: y and u units per plant, for the axes
UNITS = {"rover": ("m/s", "N"), "welding": ("K/s", "kW"), "lti": ("output units", "input units")}


def color(name: str, order: list[str] | None = None) -> str:
    if name in COLORS:
        return COLORS[name]
    i = (order or [name]).index(name) if order and name in order else 0
    return _SPARE[i % len(_SPARE)]


# -- the command line ------------------------------------------------------------------------------
def add_parser(sub, add_scenario_args=None) -> None:
    """The ``plot`` subparser (``sub`` is the CLI's subparsers object)."""
    p = sub.add_parser("plot", help="draw a run (or a sweep's results) with matplotlib")
    p.add_argument("scenario", nargs="?", help="built-in name or path to a .toml file")
    p.add_argument("--sweep", metavar="RESULTS.jsonl",
                   help="draw a sweep's results (the lines `rcsmflc sweep` writes) instead")
    p.add_argument("--controllers", metavar="A,B,...",
                   help=f"controllers to draw (default: {','.join(DEFAULT_CONTROLLERS)})")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scenario field by its dotted key (repeatable)")
    p.add_argument("--seed", type=int, help="random seed (noise, rolling terrain)")
    p.add_argument("--robot", metavar="NAME|PATH.urdf",
                   help="rover scenarios: drive this robot (a shipped one's name, or a path)")
    p.add_argument("--out", metavar="FILE.png|FILE.svg",
                   help="the figure (default: plots/<scenario>-[<robot>-]<controllers>.png, "
                        "plots/<results>-sweep.png)")


def default_out(args) -> str:
    if args.sweep is not None:
        return str(Path("plots") / f"{Path(args.sweep).stem}-sweep.png")
    return str(Path("plots") / f"{Path(args.scenario).stem}.png")


def check_out(path: str) -> Path:
    """Validate ``--out`` before anything runs (ConfigError naming ``--out`` if not)."""
    from .targets import check_writable

    p = Path(path)
    if p.suffix.lower() not in SUFFIXES or p.name in SUFFIXES:
        raise ConfigError(f"--out: {path!r} must be a file name ending in .png or .svg")
    return check_writable(p, lambda problem: ConfigError(f"--out: {problem}"))


def matplotlib_pyplot():
    try:
        import matplotlib
    except ImportError:
        raise ConfigError(f"plot needs matplotlib, which is not installed: {INSTALL_HINT}") from None
    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def controller_names(text: str | None, scn=None) -> list[str]:
    """The controllers drawn: ``--controllers`` as given, else :data:`DEFAULT_CONTROLLERS`,
    the PID only where it is tuned on ``scn`` (:func:`rcsmflc.runs.laws.pid_tuned`: gains
    given, or the rover's critical damping), as ``compare`` runs it; ``scn`` None: all of
    them."""
    from ..control import base as controllers
    from ..runs import laws

    if text is None:
        return [n for n in DEFAULT_CONTROLLERS if n in controllers.names()
                and (n != "pid" or scn is None or laws.pid_tuned(scn))]
    return controllers.parse_list(text)


def save(fig, out: Path) -> None:
    """Draw ``fig`` to a hidden temporary file beside ``out``, then rename it: ``out`` is
    either the whole figure or untouched."""
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.parent / f".{out.name}.{uuid.uuid4().hex[:12]}.tmp"
    try:
        fig.savefig(tmp, format=out.suffix.lower()[1:], dpi=DPI)
        os.replace(tmp, out)
    finally:
        if tmp.exists():
            tmp.unlink()


# -- one scenario ---------------------------------------------------------------------------------
def _title(results, names) -> str:
    s = results[0].summary
    plant = s["plant"]
    where = (f"robot {os.path.basename(s['robot'])}" if s.get("robot")
             else f"plant {plant} (no robot)")
    return f"{s['scenario']} · {where} · seed {s['seed']} · {' vs '.join(names)}"


def _phases(ax_list, summary, label_ax) -> None:
    """Dotted lines at the phase boundaries of ``summary``, names on ``label_ax``."""
    phases = summary["phases"]
    for p in phases[1:]:
        for ax in ax_list:
            ax.axvline(p["start_s"], color="0.35", ls=":", lw=1.0, zorder=0)
    for p in phases:
        label_ax.annotate(p["name"], xy=(p["start_s"], 1.0), xycoords=("data", "axes fraction"),
                          xytext=(3, -3), textcoords="offset points", va="top", ha="left",
                          fontsize=8, color="0.3")


def _crossing_idx(trace) -> np.ndarray:
    c = np.asarray(trace.crossings)
    return np.flatnonzero(np.diff(c) > 0) + 1 if len(c) > 1 else np.zeros(0, dtype=int)


def wheel_damping_nms(model) -> float:
    """The wheels' joint damping summed, N m s (the robot model's rolling loss: ``b v / r^2``
    of force at speed v, as :meth:`rcsmflc.plants.rover.RoverPlant.rolling_loss_n` has it);
    0 without a model.  The model's motors are the wheels' (one per wheel hinge)."""
    if model is None:
        return 0.0
    dofs = model.jnt_dofadr[model.actuator_trnid[:, 0]]
    return float(np.sum(model.dof_damping[dofs]))


#: the rover's panels, in order: name -> height ratio
ROVER_PANELS = {"speed": 3.0, "force": 3.0, "grade": 1.5, "universe": 3.0}


def run_figure(plt, results, names, title: str | None = None, figsize=FIGSIZE_IN,
               panels: tuple[str, ...] | None = None, xlim: tuple[float, float] | None = None):
    """The figure of one scenario run by each controller in ``names`` (``results`` alike).

    ``panels`` (rover only): a subset of :data:`ROVER_PANELS`, default all four; ``xlim``
    the time range drawn (default the whole run).
    """
    plant = results[0].summary["plant"]
    if plant == "rover":
        panels = tuple(panels or ROVER_PANELS)
        fig, axes = plt.subplots(len(panels), 1, sharex=True, figsize=figsize, dpi=DPI,
                                 squeeze=False,
                                 gridspec_kw={"height_ratios": [ROVER_PANELS[p] for p in panels]})
        axes = list(axes[:, 0])
        _rover(dict(zip(panels, axes)), results, names)
    else:
        fig, axes = plt.subplots(3, 1, sharex=True, figsize=figsize, dpi=DPI,
                                 gridspec_kw={"height_ratios": [3, 2.5, 2]})
        _discrete(axes, results, names, plant)
    _phases(axes, results[0].summary, axes[0])
    axes[-1].set_xlabel("time (s)")
    axes[-1].set_xlim(*(xlim or (0.0, max(float(r.trace.t_s[-1]) for r in results
                                          if len(r.trace.t_s)))))
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8, framealpha=0.85)
    fig.suptitle(title or _title(results, names), fontsize=12)
    fig.align_ylabels(axes)
    fig.tight_layout()
    return fig


def _rover(axes: dict, results, names) -> None:
    first = results[0]
    ax_v, ax_f, ax_g, ax_u = (axes.get(k) for k in ROVER_PANELS)
    if ax_v is not None:
        ax_v.plot(first.trace.t_s, first.trace.y_d, color="k", ls="--", lw=1.0, label="v_d",
                  zorder=5)
    for r, n in zip(results, names):
        tr, c = r.trace, color(n, names)
        if ax_v is not None:
            ax_v.plot(tr.t_s, tr.y_true, color=c, lw=1.3, label=f"v, {n}")
        if ax_f is not None:
            ax_f.plot(tr.t_s, tr.extra["f_rc_n"], color=c, lw=1.3, label=f"F_RC, {n}")
        if ax_g is not None:
            ax_g.plot(tr.t_s, 100.0 * np.asarray(tr.extra["grade"]), color=c, lw=1.0,
                      label=f"under {n}" if len(results) > 1 else "grade")
        lo, hi = np.asarray(tr.universe_lo), np.asarray(tr.universe_hi)
        if ax_u is not None and np.isfinite(lo).any():
            ax_u.fill_between(tr.t_s, lo, hi, color=c, alpha=0.25, step="post", lw=0,
                              label=f"universe, {n}")
            ax_u.plot(tr.t_s, lo, color=c, lw=0.6, alpha=0.7, drawstyle="steps-post")
            ax_u.plot(tr.t_s, hi, color=c, lw=0.6, alpha=0.7, drawstyle="steps-post")
            ax_u.plot(tr.t_s, tr.extra["f_rc_n"], color=c, lw=1.1, label=f"F_RC, {n}")
            k = _crossing_idx(tr)
            if len(k):  # a rug along the axis' foot, one row per law (hundreds of them)
                row = 0.03 + 0.06 * sum(1 for lab in ax_u.get_legend_handles_labels()[1]
                                        if lab.startswith("crossings"))
                ax_u.plot(tr.t_s[k], np.full(len(k), row), ls="none", marker="|", ms=7,
                          color=c, transform=ax_u.get_xaxis_transform(),
                          label=f"crossings (narrowings), {n} ({len(k)})")
    s = first.summary
    m = s["mass_kg"] + s.get("payload_kg", 0.0)
    grade = np.asarray(first.trace.extra["grade"])
    if ax_f is not None:
        b_nms = wheel_damping_nms(first.model)
        r_m = s["wheel_radius_m"]
        v_d = np.asarray(first.trace.y_d, dtype=float)
        need = m * G * np.sin(np.arctan(grade)) + b_nms * v_d / r_m ** 2
        ax_f.plot(first.trace.t_s, need, color="k", ls="--", lw=1.2, zorder=5,
                  label=f"m g sin θ + b v_d / r² (m = {m:g} kg, wheel damping b = {b_nms:g} "
                        f"N m s, r = {r_m:g} m): what the grade and rolling resistance need")
        ax_f.set_ylabel("force (N)")
        ax_f.set_title("the adaptive term F_RC and the force the grade and the rolling "
                       "resistance need", fontsize=10, loc="left")
    if ax_v is not None:
        ax_v.set_ylabel("speed (m/s)")
        ax_v.set_title("speed and its set-point", fontsize=10, loc="left")
    if ax_g is not None:
        ax_g.set_ylabel("grade (%)")
        ax_g.set_title("grade under the robot", fontsize=10, loc="left")
    if ax_u is not None:
        ax_u.set_ylabel("F_RC, universe (N)")
        ax_u.set_title("RC-SMFLC: its universe of discourse and its crossings "
                       "(of sigma = 0 robust, e = 0 faithful)", fontsize=10, loc="left")
        if not ax_u.lines:
            ax_u.text(0.5, 0.5, "no RC-SMFLC law drawn (no universe)", transform=ax_u.transAxes,
                      ha="center", va="center", color="0.4")


def _discrete(axes, results, names, plant) -> None:
    ax_y, ax_u, ax_e = axes
    y_unit, u_unit = UNITS.get(plant, UNITS["lti"])
    first = results[0]
    ax_y.plot(first.trace.t_s, first.trace.y_d, color="k", ls="--", lw=1.0, label="y_d", zorder=5)
    for r, n in zip(results, names):
        tr, c = r.trace, color(n, names)
        ax_y.plot(tr.t_s, tr.y_true, color=c, lw=1.3, label=f"y, {n}")
        ax_u.plot(tr.t_s, tr.u, color=c, lw=1.1, label=f"u, {n}")
        lo, hi = np.asarray(tr.universe_lo), np.asarray(tr.universe_hi)
        if np.isfinite(lo).any():
            ax_u.fill_between(tr.t_s, lo, hi, color=c, alpha=0.2, step="post", lw=0,
                              label=f"universe, {n}")
        ax_e.plot(tr.t_s, np.asarray(tr.y_true) - np.asarray(tr.y_d), color=c, lw=1.1,
                  label=f"e, {n}")
    ax_e.axhline(0.0, color="k", lw=0.6)
    ax_y.set_ylabel(f"y ({y_unit})")
    ax_u.set_ylabel(f"u ({u_unit})")
    ax_e.set_ylabel(f"e = y − y_d ({y_unit})")
    what = ("cooling rate y and its set-point y_d" if plant == "welding" else "output y and y_d")
    ax_y.set_title(what, fontsize=10, loc="left")
    ax_u.set_title("control u" + (" (torch power)" if plant == "welding" else "")
                   + "; shaded: the RC-SMFLC's universe", fontsize=10, loc="left")
    ax_e.set_title("error", fontsize=10, loc="left")
    # the universe starts as the whole input range: keep the axis on what u does
    us = np.concatenate([np.asarray(r.trace.u, dtype=float) for r in results])
    us = us[np.isfinite(us)]
    if len(us):
        span = max(float(us.max() - us.min()), 1e-9)
        ax_u.set_ylim(float(us.min()) - 0.1 * span, float(us.max()) + 0.1 * span)


# -- a sweep --------------------------------------------------------------------------------------
#: the keys every line of a sweep's results carries (issue 13), besides "result" or "error"
SWEEP_KEYS = ("task", "scenario", "controller", "seed", "robot", "overrides")


def read_sweep(path: str) -> list[dict]:
    """The lines of a sweep's JSONL results (``rcsmflc sweep --out``), checked.

    A line is ``{"task", "scenario", "controller", "seed", "robot", "overrides", "result"}``
    or the same with ``"error"`` in place of ``"result"``.  Blank lines are skipped, and so
    is an unfinished last line (no newline at its end: a sweep still writing); anything else
    malformed is a ConfigError naming ``--sweep``, the file and the line.
    """
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"--sweep: cannot read {path}: {getattr(exc, 'strerror', None) or exc}") from None
    lines = text.split("\n")
    rows = []
    for i, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            row = json.loads(line)
        except json.JSONDecodeError:
            if i == len(lines):  # no newline after it: being written
                continue
            raise ConfigError(f"--sweep: {path} line {i}: not a JSON object") from None
        if not isinstance(row, dict):
            raise ConfigError(f"--sweep: {path} line {i}: not a JSON object")
        missing = [k for k in SWEEP_KEYS if k not in row]
        if missing:
            raise ConfigError(f"--sweep: {path} line {i}: no {', '.join(map(repr, missing))}")
        if ("result" in row) == ("error" in row):
            raise ConfigError(f"--sweep: {path} line {i}: needs exactly one of 'result', 'error'")
        if "result" in row:
            res = row["result"]
            if not (isinstance(res, dict) and isinstance(res.get("phases"), list)
                    and "converged" in res):
                raise ConfigError(f"--sweep: {path} line {i}: 'result' is not a run's JSON "
                                  f"object (converged, phases)")
        rows.append(row)
    if not rows:
        raise ConfigError(f"--sweep: {path} has no result lines")
    return rows


def sweep_stats(rows: list[dict]) -> dict[str, dict]:
    """Per controller (in order of appearance): runs, failed, converged, each completed run's
    settling time (:func:`rcsmflc.runs.metrics.run_settling`: ``inf`` for a run that never
    settled) and IAE (:func:`~rcsmflc.runs.metrics.run_iae`), and the settling figures the
    sweep's table reports (:func:`~rcsmflc.runs.metrics.settling_summary`)."""
    out: dict[str, dict] = {}
    for row in rows:
        st = out.setdefault(row["controller"], {"runs": 0, "failed": 0, "converged": 0,
                                                "settling_s": [], "iae": []})
        st["runs"] += 1
        if "error" in row:
            st["failed"] += 1
            continue
        res = row["result"]
        st["converged"] += bool(res["converged"])
        st["settling_s"].append(metrics.run_settling(res))
        st["iae"].append(metrics.run_iae(res))
    for st in out.values():
        st.update(metrics.settling_summary(st["settling_s"]))
    return out


def _rank_box(values: list[float], never_y: float) -> dict:
    """A box by nearest rank over every run (:func:`rcsmflc.runs.metrics.nearest_rank`; a
    settling time of a run that never settled drawn at ``never_y``, the "not settled" row):
    its median is the one the sweep's table reports."""
    def at(q):
        v = metrics.nearest_rank(values, q)
        return never_y if v is None or math.isinf(v) else v

    return {"med": at(0.5), "q1": at(0.25), "q3": at(0.75), "whislo": at(0.0),
            "whishi": at(1.0), "fliers": []}


def sweep_figure(plt, rows: list[dict], title: str = "sweep", figsize=FIGSIZE_IN):
    """Per controller: the distribution of settling time and of IAE, the converged fraction."""
    stats = sweep_stats(rows)
    names = list(stats)
    fig, (ax_s, ax_i, ax_c) = plt.subplots(1, 3, figsize=figsize, dpi=DPI,
                                           gridspec_kw={"width_ratios": [3, 3, 2]})
    rng = np.random.default_rng(0)  # the jitter of the points only
    pos = np.arange(1, len(names) + 1)
    top = 1.0
    for n in names:
        top = max([top] + [v for v in stats[n]["settling_s"] if math.isfinite(v)])
    unsettled_y = top * 1.15
    for j, n in enumerate(names):
        st, c = stats[n], color(n, names)
        settle = st["settling_s"]
        settled = np.array([v for v in settle if math.isfinite(v)], dtype=float)
        never = st["unsettled"]
        if settle:
            # the box ranks every run, one that never settled on the "not settled" row, so
            # its median line is the sweep table's median (rcsmflc.runs.metrics)
            ax_s.bxp([_rank_box(settle, unsettled_y)], positions=[pos[j]], widths=0.5,
                     showfliers=False, medianprops={"color": c, "lw": 2})
            med = st["settling_median_s"]
            ax_s.annotate(f"median {'never' if med is None else f'{med:.3g} s'}",
                          (pos[j], unsettled_y), xytext=(0, 18), textcoords="offset points",
                          ha="center", fontsize=8, color=c, fontweight="bold")
        if len(settled):
            ax_s.plot(pos[j] + rng.uniform(-0.18, 0.18, len(settled)), settled, "o", ms=3,
                      color=c, alpha=0.5)
        if never:
            ax_s.plot([pos[j]], [unsettled_y], "x", ms=8, color=c)
            ax_s.annotate(f"{never} of {len(settle)} not settled", (pos[j], unsettled_y),
                          xytext=(0, 6), textcoords="offset points", ha="center", fontsize=8,
                          color=c)
        iae = np.array(st["iae"], dtype=float)
        iae = iae[np.isfinite(iae)]
        if len(iae):  # by rank too: its median line is the table's "IAE med"
            ax_i.bxp([_rank_box(list(iae), math.inf)], positions=[pos[j]], widths=0.5,
                     showfliers=False, medianprops={"color": c, "lw": 2})
            ax_i.plot(pos[j] + rng.uniform(-0.18, 0.18, len(iae)), iae, "o", ms=3, color=c,
                      alpha=0.5)
        frac = st["converged"] / st["runs"] if st["runs"] else 0.0
        ax_c.bar(pos[j], frac, width=0.6, color=c)
        ax_c.annotate(f"{st['converged']}/{st['runs']}"
                      + (f"\n({st['failed']} failed)" if st["failed"] else ""),
                      (pos[j], frac), xytext=(0, 3), textcoords="offset points", ha="center",
                      va="bottom", fontsize=8)
    for ax in (ax_s, ax_i, ax_c):
        ax.set_xticks(pos)
        ax.set_xticklabels(names, rotation=20)
        ax.set_xlabel("controller")
        ax.grid(True, axis="y", alpha=0.3)
    ax_s.set_ylim(0.0, unsettled_y * 1.2)
    ax_s.set_ylabel("settling time, worst judged phase of a run (s)")
    ax_s.set_title("settling time (box by rank over all runs, unsettled as never)",
                   fontsize=10)
    ax_i.set_ylabel("IAE, summed over the judged phases (units of e · s)")
    ax_i.set_title("IAE", fontsize=10)
    all_iae = [v for n in names for v in stats[n]["iae"] if v > 0 and math.isfinite(v)]
    if all_iae and max(all_iae) / min(all_iae) > 30:
        ax_i.set_yscale("log")
    ax_c.set_ylim(0.0, 1.15)
    ax_c.set_ylabel("converged fraction (of all runs, failures included)")
    ax_c.set_title("converged", fontsize=10)
    scen = sorted({r["scenario"] for r in rows})
    fig.suptitle(f"{title} · {len(rows)} runs · {', '.join(scen)}", fontsize=12)
    fig.tight_layout()
    return fig
