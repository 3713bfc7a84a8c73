"""Command line: ``rcsmflc list``, ``rcsmflc robots``, ``rcsmflc run SCENARIO [...]``, ``rcsmflc
compare SCENARIO``, ``rcsmflc sweep SPEC.toml`` (:mod:`rcsmflc.runs.sweep`), ``rcsmflc extract
SCENARIO`` (a rule base from a run, :mod:`rcsmflc.control.rulebase`).

``run`` and ``compare`` write a Rerun recording by default (``recordings/<scenario>-
<controller>.rrd``, ``recordings/<scenario>-compare.rrd``; a robot other than the default rover
is named after the scenario: ``recordings/rover-uphill-jackal_like-rcsmflc.rrd``); ``--rrd
PATH`` chooses the file,
``--no-rrd`` skips it, ``--spawn`` / ``--connect [ADDR]`` / ``--serve`` also send it to a live
viewer (see :mod:`rcsmflc.views.recording`).

Exit status: 0 when the run completed (converged or not), 2 for bad input (one line on
stderr naming the field; nothing run, nothing written), 1 when the run itself failed (a
plant fault, a numerical error), 130 when interrupted (Ctrl-C), 143 when terminated
(SIGTERM, handled as Ctrl-C), 141 when stdout was closed early (``| head``: silently, as
a command killed by SIGPIPE).  A run that fails or is interrupted still writes its
recording with what ran so far, and says so; an interrupted write leaves no file.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import sys
import textwrap
import threading
import time
from pathlib import Path
from typing import TextIO

from .config import ConfigError, forget_warnings
from .control import base as controllers
from .plants.base import PlantFault
from .runs import laws
from .runs import scenario as scenarios
from .runs.stops import EXIT_BROKEN_PIPE, STOP_SIGNALS, Stop, on_stop_signal, stop_name, stop_status
from .views import targets

#: progress is shown only for runs that last longer than this, s (short runs stay silent)
PROGRESS_AFTER_S = 2.0
#: columns of the comparison table, per phase: (JSON key, header)
COMPARE_COLUMNS = (("settling_time_s", "settle s"), ("final_abs_error", "final |e|"),
                   ("iae", "IAE"), ("overshoot", "overshoot"), ("control_tv", "TV"))
#: a rover comparison's whole-run columns after the phases': how well the line was held
RUN_COLUMNS = (("lateral_drift_m", "drift m"), ("max_abs_heading_error_rad", "|heading| rad"))
#: the width ``compare``'s table keeps within (but for a name longer than it), columns
COMPARE_WIDTH = 100


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit 2, like every other bad input
        self.exit(2, f"rcsmflc: error: {message}\n")


def _add_scenario_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", help="built-in name or path to a .toml file")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scenario field by its dotted key (repeatable)")
    p.add_argument("--seed", type=int, help="random seed (noise, rolling terrain)")
    p.add_argument("--robot", metavar="NAME|PATH.urdf",
                   help="rover scenarios: drive this robot instead of rover.robot: a shipped "
                        "robot's name (`rcsmflc robots`) or a URDF (or MJCF .xml) path, "
                        "relative to the working directory")
    p.add_argument("--json", action="store_true", help="print exactly one JSON object")
    p.add_argument("--quiet", action="store_true",
                   help="no progress and no summary line (the table or JSON still printed)")


def _add_recording_args(p: argparse.ArgumentParser, default: str) -> None:
    g = p.add_argument_group("recording (Rerun)")
    where = g.add_mutually_exclusive_group()
    where.add_argument("--rrd", metavar="PATH", help=f"recording file (default: {default})")
    where.add_argument("--no-rrd", action="store_true", help="write no recording file")
    live = g.add_mutually_exclusive_group()
    live.add_argument("--spawn", action="store_true", help="also stream to a new native viewer")
    live.add_argument("--connect", nargs="?", const="", metavar="ADDR",
                      help="also stream to a running viewer: a port or "
                           f"rerun+http://HOST:PORT/proxy (default {targets.DEFAULT_CONNECT_URL})")
    live.add_argument("--serve", action="store_true",
                      help="also host the web viewer and a gRPC server, then serve until Ctrl-C")
    g.add_argument("--grpc-port", type=int, default=targets.DEFAULT_GRPC_PORT, metavar="N",
                   help=f"gRPC port of --spawn and --serve (default {targets.DEFAULT_GRPC_PORT})")
    g.add_argument("--web-port", type=int, default=targets.DEFAULT_WEB_PORT, metavar="N",
                   help=f"HTTP port of the --serve web viewer (default {targets.DEFAULT_WEB_PORT})")


def _parser() -> argparse.ArgumentParser:
    ap = _Parser(prog="rcsmflc", description="RC-SMFLC (Tzafestas & Rigatos 1999) scenarios.")
    sub = ap.add_subparsers(dest="command", required=True, parser_class=_Parser)
    sub.add_parser("list", help="built-in scenarios, one line each")
    sub.add_parser("robots", help="shipped robots (--robot NAME), one line each")
    run = sub.add_parser("run", help="run a scenario headless (and record it)")
    _add_scenario_args(run)
    run.add_argument("--controller", help="controller name (overrides controller.name)")
    _add_recording_args(run, "recordings/<scenario>-<controller>.rrd")
    cmp_ = sub.add_parser("compare", help="run several controllers on one scenario, one table")
    _add_scenario_args(cmp_)
    cmp_.add_argument("--controllers", metavar="A,B,...",
                      help="controllers to compare (default: all that apply to the scenario)")
    cmp_.add_argument("--heading", metavar="A,B,...", nargs="?", const="rcsmflc,pid,none",
                      help="compare the heading loop's controllers instead (rover; the speed "
                           "loop stays the scenario's; default list: rcsmflc,pid,none)")
    cmp_.add_argument("--wide", action="store_true",
                      help="one wide table, every phase's columns side by side (default: a "
                           f"table per phase, within {COMPARE_WIDTH} columns)")
    _add_recording_args(cmp_, "recordings/<scenario>-compare.rrd")
    ex = sub.add_parser("extract", help="run a scenario and form a Sugeno rule base from it "
                                        "(Section 5.3)")
    _add_scenario_args(ex)
    ex.add_argument("--controller", help="the law the rule base is learnt from (default: the "
                                         "scenario's, rcsmflc)")
    ex.add_argument("--out", metavar="RULES.toml",
                    help="rules file (default: rules/<scenario>-<controller>.toml, the robot "
                         "named too when not the default rover)")
    ex.add_argument("--subsets", default="7x7", metavar="NExNEDOT",
                    help="subsets of e by subsets of edot (default 7x7)")
    ex.add_argument("--fit", choices=rulebase_fits(), default="reached",
                    help="samples fitted: from the first zero crossing of e on (reached, "
                         "default) or all")
    ex.add_argument("--min-support", type=float, metavar="FRAC", default=None,
                    help="a rule with support below FRAC of the samples fitted is filled from "
                         "its neighbours (default 0.001)")
    ex.add_argument("--edot-filter-s", type=float, default=0.0, metavar="S",
                    help="low-pass time constant of edot, s (default 0: the backward difference)")
    _add_recording_args(ex, "recordings/<scenario>-<controller>-rules.rrd")
    sw = sub.add_parser("sweep", help="many runs from a sweep spec (TOML), one JSON line each")
    sw.add_argument("spec", metavar="SPEC.toml", help="the sweep spec")
    sw.add_argument("--workers", type=int, metavar="N",
                    help="local worker processes (default: the machine's cores)")
    sw.add_argument("--address", metavar="tcp://HOST:PORT",
                    help="run on this Dask scheduler instead (needs the [dask] extra)")
    sw.add_argument("--worker-timeout", type=float, metavar="S",
                    help="with --address: fail (exit 1, lines kept) after S seconds with no "
                         "Dask worker while runs remain (default 60)")
    sw.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                    help="override a scenario field in every run, as run --set does (repeatable)")
    sw.add_argument("--limit", type=int, metavar="N",
                    help="run only the first N tasks, in the spec's order")
    sw.add_argument("--out", metavar="FILE.jsonl", help="output (default: sweeps/<spec>.jsonl)")
    sw.add_argument("--resume", action="store_true", help="skip the tasks already in --out")
    sw.add_argument("--rrd", metavar="worst:K",
                    help="afterwards, re-run and record the K worst runs of each controller")
    sw.add_argument("--json", action="store_true", help="print exactly one JSON object")
    sw.add_argument("--quiet", action="store_true", help="no progress and no closing line")
    from .views import plot  # matplotlib is imported by its handler only

    plot.add_parser(sub)
    return ap


def main(argv: list[str] | None = None) -> int:
    """Run the command line ``argv`` (default: ``sys.argv[1:]``); returns the exit status.

    SIGINT and SIGTERM get one handler, installed here (not at import) and restored on
    return.  With ``argv`` None this is the command itself, about to exit: the two signals
    are then left ignored, since the interpreter's shutdown (tens of ms with Rerun loaded)
    would otherwise restore their default action, and a Ctrl-C after a complete run
    would kill the process by the signal instead of its exit status.
    """
    Stop.signum, Stop.decided = None, False
    forget_warnings()
    handled = threading.current_thread() is threading.main_thread()  # signal.signal's rule
    previous = [signal.signal(sig, on_stop_signal) for sig in STOP_SIGNALS] if handled else []
    try:
        return _main(argv)
    except KeyboardInterrupt:  # a second signal while the first one's outcome was reported
        return stop_status()
    finally:
        Stop.decided = True
        for sig, old in zip(STOP_SIGNALS, previous):
            signal.signal(sig, signal.SIG_IGN if argv is None else old)


def _main(argv: list[str] | None) -> int:
    try:
        args = _parser().parse_args(argv)
        if args.command == "list":
            status = _list()
        elif args.command == "robots":
            status = _robots()
        elif args.command == "compare":
            status = _compare(args)
        elif args.command == "plot":
            status = _plot(args)
        elif args.command == "extract":
            status = _extract(args)
        elif args.command == "sweep":
            from .runs import sweep

            status = sweep.main(args, targets.check_path, _record_worst)
        else:
            status = _run(args)
        # Decided before the last flush: what is printed is complete once written (a pipe
        # buffers it), and a reader that sees it and signals at once changes nothing.
        Stop.decided = True
        sys.stdout.flush()
        return status
    except SystemExit as exc:  # argparse, and _write's statuses
        return exc.code if isinstance(exc.code, int) else 0 if exc.code is None else 1
    except ConfigError as exc:
        print(f"rcsmflc: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"rcsmflc: {stop_name()}", file=sys.stderr)
        return stop_status()
    except BrokenPipeError:  # the reader left (`| head`): nothing more to say to anyone
        _discard_stdout()
        return EXIT_BROKEN_PIPE
    except Exception as exc:  # a bug, not bad input: one line, exit 1 (RCSMFLC_DEBUG=1 re-raises)
        if os.environ.get("RCSMFLC_DEBUG"):
            raise
        print(f"rcsmflc: run failed: internal error {type(exc).__name__}: {exc} "
              f"(set RCSMFLC_DEBUG=1 for the traceback)", file=sys.stderr)
        return 1


def _discard_stdout() -> None:
    """Point stdout's descriptor at /dev/null: the interpreter's last flush of what is
    still buffered would fail on the closed pipe again, with a message on stderr."""
    try:
        fd = os.open(os.devnull, os.O_WRONLY)
        os.dup2(fd, sys.stdout.fileno())
        os.close(fd)
    except (OSError, ValueError):  # no descriptor (a captured stream): nothing to flush
        pass


def _list() -> int:
    for name, path in scenarios.builtin().items():
        try:
            desc = scenarios.load_raw(str(path))[0].get("description", "")
        except ConfigError:
            desc = "(unreadable)"
        print(f"{name:20s} {desc.splitlines()[0] if desc else ''}")
    return 0


def _robots() -> int:
    """``rcsmflc robots``: the shipped robots' names (``--robot NAME``), files and what they
    are, as ``list`` lists the scenarios."""
    from .resources import ROBOTS

    for name, (file, desc) in ROBOTS.items():
        print(f"{name:14s} {file:19s} {desc}")
    return 0


# -- progress -------------------------------------------------------------------------------------
class Progress:
    """Progress of a long run on stderr: silent for the first ``after_s``, then at most one
    update per ``every_s`` (rewritten in place on a terminal, one line each otherwise).

    Call it with the fraction done (the runner's ``progress`` callback); :meth:`done` ends
    the line, at 100 % with the run's own stepping time (the summary's ``wall_time_s``) once
    the run is complete.  The clock starts at the first call, when the stepping has begun
    (the plant's build before it is not the run's time).  ``label`` says what runs, e.g.
    ``rover-uphill/pid``.
    """

    def __init__(self, label: str, stream: TextIO | None = None, after_s: float = PROGRESS_AFTER_S,
                 every_s: float = 1.0) -> None:
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.after_s = after_s
        self.every_s = every_s
        self.t0: float | None = None
        self._last = -1e9
        self._shown = False
        self._tty = bool(getattr(self.stream, "isatty", lambda: False)())

    def __call__(self, fraction: float) -> None:
        now = time.monotonic()
        if self.t0 is None:
            self.t0 = now
        elapsed = now - self.t0
        if elapsed < self.after_s or now - self._last < self.every_s:
            return
        self._last = now
        self._shown = True
        self._line(fraction, elapsed)

    def _line(self, fraction: float, elapsed_s: float) -> None:
        text = (f"rcsmflc: {self.label}: {100.0 * min(max(fraction, 0.0), 1.0):3.0f} % "
                f"({elapsed_s:.1f} s)")
        self.stream.write(f"\r{text}" if self._tty else f"{text}\n")
        self.stream.flush()

    @property
    def shown(self) -> bool:
        """Whether anything was printed (the run was long enough)."""
        return self._shown

    def done(self, wall_s: float | None = None) -> None:
        """End the line; ``wall_s`` (the summary's stepping time) when the run completed:
        a last update then says 100 % and that time."""
        if self._shown and wall_s is not None:
            self._line(1.0, wall_s)
        if self._shown and self._tty:
            self.stream.write("\n")
            self.stream.flush()


def _progress(args, label: str) -> Progress | None:
    return None if (args.json or args.quiet) else Progress(label)


# -- recording options ----------------------------------------------------------------------------
def _recording_target(args, scenario_name: str, controller: str):
    """The validated file to write (None for ``--no-rrd``) and the live viewers."""
    path = None
    if not args.no_rrd:
        path = (targets.check_path(args.rrd) if args.rrd is not None else
                targets.check_path(targets.default_path(scenario_name, controller), default=True))
    targets.check_port("--grpc-port", args.grpc_port)
    targets.check_port("--web-port", args.web_port)
    viewers = targets.Viewers(
        spawn=args.spawn, serve=args.serve, grpc_port=args.grpc_port, web_port=args.web_port,
        connect=None if args.connect is None else targets.connect_url(args.connect))
    if args.spawn and sys.platform.startswith("linux") and not (
            os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        # the native viewer needs a screen; without one it would fail after a 6 s wait
        raise ConfigError("--spawn: no display (DISPLAY/WAYLAND_DISPLAY unset); use --serve "
                          "for the web viewer, or open the file later with `rerun FILE.rrd`")
    return path, viewers


def _writer_ahead(path, viewers, plant: str):
    """The process that imports Rerun beside the run and writes the file after it
    (:mod:`rcsmflc.views.writer`), where it pays: a rover run (MuJoCo's imports, the world's
    build and the physics cover the process's start; a discrete plant's run of tens of ms
    would wait for it, 0.1 s longer than importing Rerun here), a file, no live viewer, and
    Rerun not imported here already (``main`` called again in one process: the import is
    paid)."""
    if plant != "rover" or path is None or viewers.any or "rerun" in sys.modules:
        return None
    from .views.writer import Writer

    return Writer.start(("mujoco",))  # what unpickling the run's model needs


def _write(results, path, viewers, names=None, writer=None) -> str | None:
    """Write the recording of ``results`` (by ``writer``'s process, if given and it can;
    closed where there is nothing to write); on Ctrl-C (SIGTERM) while writing, no file and
    exit 130 (143)."""
    if not results or (path is None and not viewers.any):
        if writer is not None:
            writer.close()
        return None
    try:
        if writer is not None and writer.write(results, path, names):
            return str(path)
        # the import too: it takes 0.35 s, long enough for a Ctrl-C to land in it
        from .views import recording  # imports Rerun: only when there is something to write

        try:
            recording.write(results, path, viewers, names)
        except recording.LiveError as exc:  # the file, if any, is complete: say where
            print(f"rcsmflc: error: {exc}{_kept(path)}", file=sys.stderr)
            raise SystemExit(1) from None
        except recording.LiveInterrupted:
            print(f"rcsmflc: {stop_name()} while sending to the live viewer{_kept(path)}",
                  file=sys.stderr)
            raise SystemExit(stop_status()) from None
    except targets.RecordingError as exc:
        print(f"rcsmflc: error: {exc} (no file written)", file=sys.stderr)
        raise SystemExit(1) from None
    except KeyboardInterrupt:
        print(f"rcsmflc: {stop_name()} while writing the recording: no file written",
              file=sys.stderr)
        raise SystemExit(stop_status()) from None
    return None if path is None else str(path)


def _kept(path) -> str:
    """``; recording: PATH`` when a file was written before a live viewer failed."""
    return f"; recording: {path}" if path is not None else ""


def _serve_forever(viewers) -> None:
    try:
        # the message inside: a Ctrl-C sent as soon as it is read can land before the
        # print has returned, and is then a stop of the serving all the same
        print(f"rcsmflc: serving the web viewer at {targets.web_viewer_url(viewers)} "
              f"(Ctrl-C to stop)", file=sys.stderr, flush=True)
        while True:
            time.sleep(1.0)
    except KeyboardInterrupt:
        print("rcsmflc: stopped serving", file=sys.stderr)


def _robot_path(args) -> str | None:
    """``--robot`` as given: the scenario loader takes a shipped robot's name, or a path
    relative to the working directory (the command line's rule for paths)."""
    return args.robot


def _file_tag(scn, what: str) -> str:
    """``what`` (a controller, ``compare``) with the scenario's robot before it when it is not
    the default rover, for the default file names: ``jackal_like-rcsmflc``."""
    label = scenarios.robot_label(scn.rover.robot) if scn.plant == "rover" else None
    return what if label is None else f"{label}-{what}"


def _completed_wall_s(result) -> float | None:
    """The stepping time of a run that completed (the progress's last line), else None."""
    return None if result is None or result.error is not None else result.summary["wall_time_s"]


def _run_recorded(args, scn, rrd_tag: str, keep_partial: bool, note: str = "",
                  ahead: bool = False):
    """Check the recording target (``recordings/<scenario>-[<robot>-]<rrd_tag>.rrd`` by
    default, :func:`_file_tag`), then
    run ``scn`` with progress; returns ``(result, path, viewers, progress, writer)``,
    ``result`` None when the run failed (said on stderr, with ``note``; ``writer`` closed
    then).  ``keep_partial``: with a recording, a fault or Ctrl-C returns the samples so far
    instead of raising.  ``ahead``: the recording's writer starts before the run
    (:func:`_writer_ahead`; None where it does not)."""
    from .runs.runner import run

    path, viewers = _recording_target(args, scn.name, _file_tag(scn, rrd_tag))
    viewers.prepare()
    recording_wanted = path is not None or viewers.any
    writer = _writer_ahead(path, viewers, scn.plant) if ahead else None
    progress = _progress(args, f"{scn.name}/{scn.controller_name}")
    result = None
    try:
        result = run(scn, progress, partial=keep_partial and recording_wanted,
                     bodies=recording_wanted)
    except (PlantFault, FloatingPointError) as exc:
        print(f"rcsmflc: run failed: {exc}{note}", file=sys.stderr)
    finally:
        if progress is not None:
            progress.done(_completed_wall_s(result))
        if result is None and writer is not None:
            writer.close()
    return result, path, viewers, progress, writer


# -- run --------------------------------------------------------------------------------------------
def _run(args) -> int:
    scn = laws.load(args.scenario, args.overrides, args.controller, args.seed,
                         _robot_path(args))
    # with a recording, a fault or Ctrl-C returns the samples so far: they are recorded
    result, path, viewers, progress, writer = _run_recorded(args, scn, scn.controller_name,
                                                            True, ahead=True)
    if result is None:
        return 1
    if progress is not None and progress.shown and path is not None:
        # a long run makes a large file: say what the wait is for
        print(f"rcsmflc: writing {path}", file=sys.stderr, flush=True)
    where = _write([result], path, viewers, writer=writer)
    result.summary["recording"] = where
    if result.error is not None:
        note = (f"; recording with what ran so far: {where}" if where else "")
        if result.interrupted:
            print(f"rcsmflc: {stop_name()} at t = {result.summary['sim_time_s']:.3f} s{note}",
                  file=sys.stderr)
            return stop_status()
        print(f"rcsmflc: run failed: {result.error}{note}", file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps(result.summary))
    else:
        print(format_table(result.summary))
        if not args.quiet:
            print(summary_line(result.summary))
    if viewers.serve:
        _serve_forever(viewers)
    return 0


def summary_line(summary: dict) -> str:
    """The one line that ends a run: verdict, times, where the recording is."""
    verdict = "converged" if summary["converged"] else "did not converge"
    if summary.get("stopped"):  # a run that ended early without a fault: its time limit
        verdict += f" ({summary['stopped']})"
    rec = summary.get("recording")
    tail = f"; recording: {rec} (open with: rerun {rec})" if rec else "; no recording file"
    return (f"{summary['scenario']} / {summary['controller']}: {verdict}, "
            f"{summary['sim_time_s']:.1f} s simulated in {summary['wall_time_s']:.2f} s{tail}")


def _robot_tag(data: dict) -> str:
    """`` (diffbot.urdf)``: the robot file of a rover run or comparison, for a title."""
    return f" ({os.path.basename(data['robot'])})" if data.get("robot") else ""


def format_table(summary: dict) -> str:
    """A readable per-phase table of a run summary."""
    head = (f"{summary['scenario']} | plant {summary['plant']}{_robot_tag(summary)} | controller "
            f"{summary['controller']} | seed {summary['seed']} | {summary['steps']} steps, "
            f"{summary['sim_time_s']:.1f} s simulated in {summary['wall_time_s']:.2f} s | "
            f"converged: {'yes' if summary['converged'] else 'no'}"
            + (f" | stopped: {summary['stopped']}" if summary.get("stopped") else ""))
    cols = ("phase", "start_s", "settle_s", "final|e|", "max|e|", "IAE", "overshoot", "TV", "events",
            "cross")
    rows = [cols]
    for p in summary["phases"]:
        st = p["settling_time_s"]
        rows.append((p["name"], f"{p['start_s']:.2f}", "-" if st is None else f"{st:.2f}",
                     f"{p['final_abs_error']:.4g}", f"{p['max_abs_error']:.4g}", f"{p['iae']:.4g}",
                     f"{p['overshoot']:.4g}", f"{p['control_tv']:.4g}", str(p["events"]),
                     str(p["crossings"])))
    widths = [max(len(r[i]) for r in rows) for i in range(len(cols))]
    lines = [head] + ["  ".join(c.rjust(w) if i else c.ljust(w) for i, (c, w) in
                                enumerate(zip(r, widths))) for r in rows]
    return "\n".join(lines)


# -- extract ----------------------------------------------------------------------------------------
def rulebase_fits() -> tuple[str, ...]:
    """The ``--fit`` choices of ``extract``."""
    from .control.rulebase import FITS

    return FITS


def _subsets(text: str) -> tuple[int, int]:
    parts = text.lower().split("x")
    if len(parts) != 2 or not all(p.strip().isdigit() for p in parts):
        raise ConfigError(f"--subsets: expected NExNEDOT such as 7x7, got {text!r}")
    return int(parts[0]), int(parts[1])


def _extract(args) -> int:
    """``rcsmflc extract``: run, form the rule base, write it and the run's recording."""
    from .config import require
    from .control import rulebase

    n_e, n_d = _subsets(args.subsets)
    require(2 <= min(n_e, n_d) and max(n_e, n_d) <= rulebase.MAX_SUBSETS, "--subsets",
            f"each count must be in [2, {rulebase.MAX_SUBSETS}], got {args.subsets!r}")
    frac = rulebase.DEFAULT_MIN_SUPPORT_FRAC if args.min_support is None else args.min_support
    require(0 <= frac < 1, "--min-support", f"must be in [0, 1), got {frac:g}")
    require(0 <= args.edot_filter_s < 3600, "--edot-filter-s",
            f"must be in [0, 3600) s, got {args.edot_filter_s:g}")
    scn = laws.load(args.scenario, args.overrides, args.controller, args.seed,
                         _robot_path(args))
    out = Path(args.out if args.out is not None else
               targets.default_path(scn.name, _file_tag(scn, scn.controller_name))
               .with_suffix(".toml"))
    if args.out is None:
        out = Path("rules") / out.name
    if out.suffix != ".toml":
        raise ConfigError(f"--out: the rules file must end in .toml, got {str(out)!r}")
    targets.check_writable(out, lambda problem: ConfigError(f"--out: {problem}"))
    # the rules need the whole run: a fault or Ctrl-C stops the command, nothing written
    result, path, viewers, _, _ = _run_recorded(args, scn, f"{scn.controller_name}-rules",
                                                False, " (no rules file written)")
    if result is None:
        return 1
    try:
        rules = rulebase.extract(result, n_e, n_d, args.fit, frac, args.edot_filter_s,
                                 args.overrides)
    except rulebase.ExtractError as exc:
        print(f"rcsmflc: extract failed: {exc} (no rules file written)", file=sys.stderr)
        return 1
    rulebase.write(rules, out)
    if path is not None or viewers.any:
        from .views.rule_surface import RuleSurface  # imports Rerun: only when there is a recording

        result.attachments.append(RuleSurface(rules))
    where = _write([result], path, viewers)
    n_rules = n_e * n_d
    if args.json:
        print(json.dumps({"rules": str(out), "rules_count": n_rules,
                          "filled": rules.filled_count, "min_support": rules.min_support,
                          "e_centres": list(rules.e_centres),
                          "edot_centres": list(rules.edot_centres),
                          "provenance": rules.provenance, "run": result.summary,
                          "recording": where}))
    else:
        print(format_table(result.summary))
        fitted = rules.provenance["samples_fitted"]
        print(f"rule base {n_e} x {n_d}: {rules.filled_count} of {n_rules} rules filled from "
              f"their neighbours (a support below {rules.min_support:.4g} samples: "
              f"{frac:g} of the {fitted} fitted); written to {out}")
        if not args.quiet:
            result.summary["recording"] = where
            print(summary_line(result.summary))
    if viewers.serve:
        _serve_forever(viewers)
    return 0


# -- plot ---------------------------------------------------------------------------------------------
def _plot(args) -> int:
    """The ``plot`` command: the runs here, the figure by :mod:`rcsmflc.views.plot`."""
    from .views import plot  # imports matplotlib: only for this command

    if (args.scenario is None) == (args.sweep is None):
        raise ConfigError("plot: give a SCENARIO or --sweep RESULTS.jsonl (one of the two)")
    if args.sweep is not None and (args.controllers or args.overrides or args.seed is not None
                                   or args.robot):
        raise ConfigError("--sweep: --controllers, --set, --seed and --robot apply to a "
                          "SCENARIO only")
    out = plot.check_out(args.out if args.out is not None else _plot_out(args))
    plt = plot.matplotlib_pyplot()
    if args.sweep is not None:
        rows = plot.read_sweep(args.sweep)
        fig = plot.sweep_figure(plt, rows, title=f"sweep {Path(args.sweep).name}")
    else:
        from .runs.runner import run

        names = plot.controller_names(args.controllers, laws.load(
            args.scenario, args.overrides, None, args.seed, args.robot))
        scns = [laws.load(args.scenario, args.overrides, n, args.seed, args.robot)
                for n in names]
        results = []
        for name, scn in zip(names, scns):
            try:
                results.append(run(scn))
            except (PlantFault, FloatingPointError) as exc:
                print(f"rcsmflc: run failed: {name}: {exc} (no file written)", file=sys.stderr)
                return 1
        fig = plot.run_figure(plt, results, names)
    plot.save(fig, out)
    plt.close(fig)
    print(f"rcsmflc: plot written: {out}")
    return 0


def _plot_out(args) -> str:
    """The default figure: ``plots/<results>-sweep.png`` for a sweep; for a scenario
    ``plots/<scenario>-[<robot>-]<controller>_<controller>....png`` (``rover-uphill-
    jackal_like-rcsmflc_pid.png``), so the figures of two robots or of two sets of controllers
    do not overwrite each other."""
    from .views import plot

    if args.sweep is not None:
        return plot.default_out(args)
    scn = laws.load(args.scenario, args.overrides, None, args.seed, args.robot)
    names = "_".join(plot.controller_names(args.controllers, scn))
    return str(Path("plots") / targets.default_path(scn.name, _file_tag(scn, names))
               .with_suffix(".png").name)


# -- sweep ---------------------------------------------------------------------------------------------
def _record_worst(spec, lines: list[dict], order: list[str], k: int, quiet: bool) -> list[dict]:
    """Re-run the ``k`` worst runs of each controller here and write their recordings
    (``recordings/<spec>/<controller>-worst<i>-<task>.rrd``); a run is deterministic, so the
    re-run is the same run.  A run that cannot be built (its error line says why) is skipped
    for the next worst; a run that failed on the way is recorded up to its fault."""
    from .runs import sweep
    from .runs.runner import run
    from .views import recording

    by_id = {t.id: t for t in spec.tasks}
    made = []
    for ctl in order:
        i = 0
        for ln in sweep.worst(lines, ctl):
            if i == k:
                break
            task = by_id[ln["task"]]
            path = Path("recordings") / spec.name / f"{ctl}-worst{i + 1}-{task.id}.rrd"
            try:
                scn = laws.load(task.ref, task.set_args(), task.controller, task.seed)
                res = run(scn, partial=True, bodies=True)
            except ConfigError as exc:
                if not quiet:
                    print(f"rcsmflc: {ctl}: {task.id} not recorded, it cannot run: "
                          f"{sweep._one_line(exc)}", file=sys.stderr)
                continue
            i += 1
            try:
                recording.write([res], path)
            except recording.RecordingError as exc:
                print(f"rcsmflc: error: {exc} (no file written)", file=sys.stderr)
                continue
            made.append({"controller": ctl, "rank": i, "task": task.id, "path": str(path)})
            if not quiet:
                print(f"rcsmflc: recorded {ctl} worst {i}: {path}", file=sys.stderr)
    return made


# -- compare ----------------------------------------------------------------------------------------
def applicable_controllers(scn) -> list[str]:
    """The controllers ``compare`` runs by default on ``scn``.

    The RC-SMFLC laws always (they need no model); a baseline when the scenario configures
    it in ``[controller.NAME]`` (its gains and model estimates f_hat, b_hat are
    plant-specific, and its defaults mean nothing elsewhere); ``none`` on the rover only,
    where it is the hybrid PD + feedforward law without an adaptive term (on the welding
    plant it would be no control at all).
    """
    names = [n for n in ("rcsmflc", "rcsmflc-faithful") if n in controllers.names()]
    names += [n for n in controllers.names()
              if n not in names and n != "none"
              and (laws.pid_tuned(scn) if n == "pid" else isinstance(scn.controller.get(n), dict))]
    if scn.plant == "rover" and "none" in controllers.names():
        names.append("none")
    return names


def _compare_names(args, scn) -> list[str]:
    if args.heading is not None:
        if args.controllers is not None:
            raise ConfigError("--heading: compares the heading loop's controllers, "
                              "--controllers the speed loop's; give one of them")
        if scn.plant != "rover":
            raise ConfigError(f"--heading: scenario {scn.name!r} is not a rover scenario "
                              f"(plant = {scn.plant!r}): it has no heading loop")
        return controllers.parse_list(args.heading, "--heading")
    if args.controllers is None:
        return applicable_controllers(scn)
    return controllers.parse_list(args.controllers)


def _compare_scenario(args, name: str, robot):
    """The scenario of one row: ``name`` as the speed law, or with ``--heading`` as the
    heading loop's controller."""
    if args.heading is not None:
        return laws.load(args.scenario, [*args.overrides, f"heading.controller={name}"],
                              None, args.seed, robot)
    return laws.load(args.scenario, args.overrides, name, args.seed, robot)


def _compare(args) -> int:
    from .runs.runner import run

    robot = _robot_path(args)
    scn0 = laws.load(args.scenario, args.overrides, None, args.seed, robot)
    names = _compare_names(args, scn0)
    # every controller's scenario is validated before anything runs
    scns = [_compare_scenario(args, n, robot) for n in names]
    if args.heading is not None:  # the rows, and the recording's entity paths
        names = [f"heading-{n}" for n in names]
    path, viewers = _recording_target(args, scn0.name, _file_tag(scn0, "compare"))
    viewers.prepare()
    recording_wanted = path is not None or viewers.any
    writer = _writer_ahead(path, viewers, scn0.plant)
    results, done = [], []
    interrupted = False
    for i, (name, scn) in enumerate(zip(names, scns)):
        progress = _progress(args, f"{scn.name}/{name} ({i + 1}/{len(names)})")
        res = None
        try:
            res = run(scn, progress, partial=True, bodies=recording_wanted)
        except KeyboardInterrupt:  # only outside the simulation loop (plant build)
            interrupted = True
            break
        finally:
            if progress is not None:
                progress.done(_completed_wall_s(res))
        results.append(res)
        done.append(name)
        if res.interrupted:
            interrupted = True
            break
    where = _write(results, path, viewers, done, writer)
    data = compare_data(scn0, done, results, where)
    if interrupted:
        note = f"; recording with the runs so far: {where}" if where else ""
        print(f"rcsmflc: {stop_name()} after {len(done)} of {len(names)} controllers{note}",
              file=sys.stderr)
        return stop_status()
    if args.json:
        print(json.dumps(data))
    else:
        print(format_compare(data, wide=args.wide))
        if not args.quiet:
            tail = f"recording: {where} (open with: rerun {where})" if where else "no recording file"
            print(f"compare {data['scenario']}: {len(done)} controllers; {tail}")
    # a fault, not a time limit (a row says either)
    failed = [r for r, res in zip(data["controllers"], results) if res.error is not None]
    for r in failed:
        print(f"rcsmflc: {r['controller']}: run failed: {r['stopped']}", file=sys.stderr)
    if viewers.serve:
        _serve_forever(viewers)
    return 1 if failed else 0


def compare_data(scn, names, results, recording_path) -> dict:
    """The comparison as data: one row per controller, the table's columns per phase."""
    rows = []
    for name, res in zip(names, results):
        s = res.summary
        rows.append({
            "controller": name,
            "converged": s["converged"],
            "stopped": s.get("stopped"),
            "steps": s["steps"],
            "sim_time_s": s["sim_time_s"],
            "wall_time_s": s["wall_time_s"],
            "phases": [{"name": p["name"], **{k: p[k] for k, _ in COMPARE_COLUMNS}}
                       for p in s["phases"]],
            **({k: s[k] for k, _ in RUN_COLUMNS} if scn.plant == "rover" else {}),
        })
    return {"scenario": scn.name, "plant": scn.plant, "seed": scn.seed,
            "robot": scn.rover.robot if scn.plant == "rover" else None,
            "columns": [k for k, _ in COMPARE_COLUMNS], "controllers": rows,
            "recording": recording_path}


def format_compare(data: dict, wide: bool = False) -> str:
    """The comparison table, rows = controllers: whether each converged (and on the rover
    how well it held the line), then per phase the settling time, final |e|, IAE, overshoot
    and control TV; a run that stopped early says why.

    By default one block per phase, each within :data:`COMPARE_WIDTH` columns however many
    phases and controllers there are (a name longer than that aside); ``wide``: one table,
    every phase's columns side by side (as wide as the phases make it).
    """
    title = (f"compare {data['scenario']} | plant {data['plant']}{_robot_tag(data)} | "
             f"seed {data['seed']} | {len(data['controllers'])} controllers")
    if wide:
        return _format_compare_wide(data, title)
    whole = [(k, h) for k, h in RUN_COLUMNS if data["plant"] == "rover"]
    rows = [[r["controller"], "yes" if r["converged"] else "no"]
            + [f"{r[k]:.4g}" for k, _ in whole] for r in data["controllers"]]
    lines = [title, *_aligned(["controller", "converged"] + [h for _, h in whole], rows)]
    for r in data["controllers"]:
        if r["stopped"]:
            lines += textwrap.wrap(f"{r['controller']} stopped: {r['stopped']}", COMPARE_WIDTH,
                                   initial_indent="  ", subsequent_indent="    ")
    for ph in _phase_names(data):
        rows = []
        for r in data["controllers"]:
            p = {q["name"]: q for q in r["phases"]}.get(ph)
            rows.append([r["controller"]] + ["-" if p is None or p[k] is None else f"{p[k]:.4g}"
                                             for k, _ in COMPARE_COLUMNS])
        lines += [f"phase {ph}",
                  *_aligned(["controller"] + [h for _, h in COMPARE_COLUMNS], rows)]
    return "\n".join(lines)


def _phase_names(data: dict) -> list[str]:
    """The phases of a comparison, in order (a run stopped early has fewer)."""
    phases: list[str] = []
    for r in data["controllers"]:
        for p in r["phases"]:
            if p["name"] not in phases:
                phases.append(p["name"])
    return phases


def _aligned(head: list[str], rows: list[list[str]]) -> list[str]:
    """A header and rows as aligned lines: the first column to the left, numbers right."""
    widths = [max(len(c[i]) for c in [head, *rows]) for i in range(len(head))]
    return ["  ".join(c.ljust(w) if i == 0 else c.rjust(w)
                      for i, (c, w) in enumerate(zip(cells, widths))).rstrip()
            for cells in [head, *rows]]


def _format_compare_wide(data: dict, title: str) -> str:
    """``compare --wide``: one table, each phase's columns under its name, side by side."""
    phases = _phase_names(data)
    whole = [(k, h) for k, h in RUN_COLUMNS if data["plant"] == "rover"]
    head2 = ["controller", "converged"] + [h for _ in phases for _, h in COMPARE_COLUMNS] \
        + [h for _, h in whole]
    rows = []
    for r in data["controllers"]:
        by_name = {p["name"]: p for p in r["phases"]}
        row = [r["controller"], "yes" if r["converged"] else "no"]
        for ph in phases:
            p = by_name.get(ph)
            for k, _ in COMPARE_COLUMNS:
                v = None if p is None else p[k]
                row.append("-" if v is None else f"{v:.4g}")
        row += [f"{r[k]:.4g}" for k, _ in whole]
        if r["stopped"]:
            row.append(f"stopped: {r['stopped']}")
        rows.append(row)
    ncol = len(head2)
    widths = [max([len(head2[i])] + [len(r[i]) for r in rows]) for i in range(ncol)]
    # each phase name spans its columns (widened if the name is longer than they are)
    k = len(COMPARE_COLUMNS)
    line1 = [" " * widths[0], " " * widths[1]]
    for j, ph in enumerate(phases):
        cols = range(2 + j * k, 2 + (j + 1) * k)
        span = sum(widths[i] for i in cols) + 2 * (k - 1)
        if len(ph) > span:
            widths[cols[-1]] += len(ph) - span
            span = len(ph)
        line1.append(ph.center(span, "-") if len(ph) + 2 <= span else ph.ljust(span))

    def fmt(cells):
        out = [c.ljust(widths[i]) if i == 0 else c.rjust(widths[i])
               for i, c in enumerate(cells[:ncol])]
        return "  ".join(out + cells[ncol:])

    return "\n".join([title, "  ".join(line1).rstrip(), fmt(head2)] + [fmt(r) for r in rows])

if __name__ == "__main__":
    sys.exit(main())
