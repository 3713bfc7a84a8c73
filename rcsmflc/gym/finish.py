"""An episode's samples made into the :class:`~rcsmflc.runs.trace.RunResult` a rover run gives.

The run's own tail (:meth:`rcsmflc.runs.rover_run.RoverLoop.finish`) does it, so an episode's
``info["summary"]`` is the summary ``rcsmflc run --json`` prints and its recording has the
layout of ``rcsmflc run``'s.
"""

from __future__ import annotations

from ..runs import laws
from ..runs.trace import RunResult


def finish(ep, stop: BaseException | None) -> RunResult:
    """The :class:`RunResult` of episode ``ep`` (a :class:`rcsmflc.gym.env._Episode`);
    ``stop`` is the plant fault that ended it, if one did."""
    ctl = ep.inspect
    res = ep.loop.finish(ep.scn, ep.hyb, stop, ep.visuals,
                         law_params=laws.params_of(ep.scn, ctl.name or None))
    res.summary["controller"] = ep.controller_name
    return res
