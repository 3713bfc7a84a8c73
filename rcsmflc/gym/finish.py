"""An episode's samples made into the :class:`~rcsmflc.runs.trace.RunResult` a rover run gives.

The run's own tail (:func:`rcsmflc.runs.rover_run.finish`) does it, so an episode's
``info["summary"]`` is the summary ``rcsmflc run --json`` prints and its recording has the
layout of ``rcsmflc run``'s.
"""

from __future__ import annotations

from ..runs import laws
from ..runs.rover_run import finish as finish_run
from ..runs.trace import RunResult


def finish(ep, stop: BaseException | None) -> RunResult:
    """The :class:`RunResult` of episode ``ep`` (a :class:`rcsmflc.gym.env._Episode`);
    ``stop`` is the plant fault that ended it, if one did."""
    ctl = ep.inspect
    res = finish_run(ep.scn, ep.plant, ep.hyb, ctl, ep.rec, ep.pose_k, ep.pose_p,
                     ep.body_p if ep.bodies else None, ep.body_q if ep.bodies else None,
                     ep.heading, ep.h_rec, ep.h_every, ep.wall_s, stop, ep.visuals,
                     law_params=laws.params_of(ep.scn, ctl.name or None))
    res.summary["controller"] = ep.controller_name
    return res
