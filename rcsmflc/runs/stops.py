"""How a command stops on a signal: the exit statuses, the one handler of SIGINT and SIGTERM,
and how the messages name the stop.  Shared by :mod:`rcsmflc.cli` and :mod:`rcsmflc.runs.sweep`.
And how a rover run stopped by its time limit names the field that sets it
(:func:`time_limit_note`).

The handler raises :class:`KeyboardInterrupt` for SIGINT and
:class:`rcsmflc.plants.base.Terminated` (a KeyboardInterrupt) for SIGTERM, so a run keeps its
samples either way; once the command's outcome is decided (its output complete) a signal
changes nothing.
"""

from __future__ import annotations

import signal

from ..plants.base import Terminated

#: exit status after Ctrl-C (128 + SIGINT, as a shell reports it)
EXIT_INTERRUPTED = 130
#: exit status after SIGTERM (128 + SIGTERM): stopped as by Ctrl-C, but a shell, a service
#: manager or a batch system that sent SIGTERM sees its own signal in the status
EXIT_TERMINATED = 143
#: exit status when stdout was closed before the output was complete (128 + SIGPIPE: what
#: a shell reports for a command killed by SIGPIPE, e.g. ``seq 1000000 | head -1``)
EXIT_BROKEN_PIPE = 141
#: the signals that stop a command the way Ctrl-C does
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Stop:
    """What the signal handler knows: which signal stopped the command, and whether its
    outcome is decided (the output complete), after which a signal changes nothing."""

    signum: int | None = None
    decided = False


def on_stop_signal(signum, frame) -> None:
    if Stop.decided:
        return
    Stop.signum = signum
    raise KeyboardInterrupt if signum == signal.SIGINT else Terminated


def stop_status() -> int:
    return EXIT_TERMINATED if Stop.signum == signal.SIGTERM else EXIT_INTERRUPTED


def stop_name() -> str:
    """How the messages name the stop: ``interrupted`` (Ctrl-C) or ``terminated (SIGTERM)``."""
    return "terminated (SIGTERM)" if Stop.signum == signal.SIGTERM else "interrupted"


def time_limit_note(limit_s: float, given: bool) -> str:
    """How a rover run's time-limit stop names the limit (the run simulated ``limit_s``) and
    the field that sets it: ``rover.max_duration_s`` (``given``: the scenario set it), or
    the limit computed from the profile that ``rover.max_duration_s`` would replace."""
    if given:
        return f"rover.max_duration_s = {limit_s:.4g} s"
    return (f"time limit {limit_s:.4g} s from the profile, speed.ramp_s + 2 x length / "
            f"speed.target_mps + 10 s; rover.max_duration_s sets another")
