"""The faithful law's two open readings of the paper (issue 29): how long an iteration lasts
(``iteration_period_s``) and where the operating points sit (``operating_points``)."""

from __future__ import annotations

import numpy as np
import pytest

from rcsmflc.config import ConfigError
from rcsmflc.control import make
from rcsmflc.runs import laws
from rcsmflc.runs.runner import run

HELD_NODES = ["controller.iteration_period_s=0.5", 'controller.operating_points="nodes"']


def _faithful(**params):
    return make("rcsmflc-faithful", params, 0.01, 0.0, 10.0, u_initial=0.0)


def test_with_centres_the_universe_s_end_is_out_of_reach_and_with_nodes_it_is_not():
    """On the universe [0, 7] in 7 segments, increasing from inside stops at the top
    segment's centre (6.5) with centres, and at the universe's end (7.0) with nodes."""
    for points, top in (("centres", 6.5), ("nodes", 7.0)):
        ctl = _faithful(universe_lo=0.0, universe_hi=7.0, u0=3.0, operating_points=points)
        u = ctl.u
        for _ in range(30):
            ctl.u = u = ctl._shift(+1)
        assert u == pytest.approx(top, abs=1e-12), points


def test_a_held_iteration_keeps_u_between_iterations():
    """With iteration_period_s = 0.5 s at a 10 ms sample, u changes at most every 50 samples
    and the law counts one event per iteration."""
    ctl = _faithful(iteration_period_s=0.5)
    us = [ctl.update(y, 50.0) for y in np.linspace(0.0, 40.0, 500).tolist()]
    changes = [k for k in range(1, 500) if us[k] != us[k - 1]]
    assert changes and all(k % 50 == 0 for k in changes)
    assert ctl.events == 10


def test_read_per_sample_the_faithful_law_rails_on_the_welding_step():
    """Every sample an iteration (the default reading): the output ends far from 50 K/s
    (more than 100 K/s off), u pinned over the last second at the universe's top operating
    point, more than five times the 1.68 kW that holds the set-point."""
    res = run(laws.load("welding-step", [], "rcsmflc-faithful"))
    last = res.summary["phases"][-1]
    assert last["final_abs_error"] > 100.0 and last["settling_time_s"] is None
    tail = res.trace.u[-100:]
    assert np.ptp(tail) == 0.0 and tail[-1] > 5 * 1.68


def test_held_half_a_second_with_nodes_the_paper_s_law_alone_settles_the_welding_step():
    """u held 0.5 s per iteration (about two of the plant's time constants) with the
    operating points on the segments' ends: the four rules and the narrowing alone bring
    the cooling rate to 50 K/s (settled in the 2 % band, final |e| below 0.1 % of it)."""
    last = run(laws.load("welding-step", HELD_NODES, "rcsmflc-faithful")).summary["phases"][-1]
    assert last["settling_time_s"] is not None and last["final_abs_error"] < 0.05


def test_no_reading_tracks_a_ramp():
    """Once narrowed the universe never widens: on welding-ramp-up even the held, nodes
    reading ends its hold more than 10 K/s off (the robust law: below 0.001)."""
    last = run(laws.load("welding-ramp-up", HELD_NODES, "rcsmflc-faithful")).summary["phases"][-1]
    assert last["final_abs_error"] > 10.0


@pytest.mark.parametrize("assignment, field", [
    ("controller.iteration_period_s=0", "iteration_period_s"),
    ("controller.iteration_period_s=1e9", "iteration_period_s"),
    ('controller.operating_points="corners"', "operating_points"),
])
def test_a_bad_reading_is_refused_naming_its_field(assignment, field):
    """An iteration period out of range or an unknown layout is one ConfigError naming it."""
    with pytest.raises(ConfigError, match=field):
        laws.load("welding-step", [assignment], "rcsmflc-faithful")
