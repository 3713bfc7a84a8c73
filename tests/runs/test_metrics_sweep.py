"""One definition of a sweep's settling figures (issue 31, point 5): rcsmflc.runs.metrics,
used by the sweep's table (rcsmflc.runs.sweep.summarize) and its plot
(rcsmflc.views.plot.sweep_stats), on real runs."""

from __future__ import annotations

import math

import pytest

from rcsmflc.runs import metrics, sweep
from rcsmflc.runs import scenario as scenarios
from rcsmflc.runs.runner import run


def test_unsettled_runs_rank_as_never():
    """Of 1, 2, 3 s and one run that never settled, the median is 2 s (nearest rank over
    all four, not 2 s of the three settled by luck: over [1, 2, 3] it would also be 2, so
    the five-run case checks the difference), and p95 and max are None; of 1, 2 s and three
    unsettled the median is None (never), where the settled runs alone give 1 s."""
    s = metrics.settling_summary([1.0, 2.0, 3.0, math.inf])
    assert s == {"settling_median_s": 2.0, "settling_p95_s": None, "settling_max_s": None,
                 "unsettled": 1}
    s = metrics.settling_summary([1.0, 2.0, math.inf, math.inf, math.inf])
    assert s["settling_median_s"] is None and s["unsettled"] == 3
    assert metrics.settling_summary([]) == {"settling_median_s": None, "settling_p95_s": None,
                                            "settling_max_s": None, "unsettled": 0}


def test_nearest_rank_takes_a_value_of_the_list():
    """nearest_rank returns one of the values, no interpolation: the median of 1..4 is 2,
    its 95th percentile 4, and the median of [inf] is inf."""
    assert metrics.nearest_rank([4.0, 1.0, 3.0, 2.0], 0.5) == 2.0
    assert metrics.nearest_rank([4.0, 1.0, 3.0, 2.0], 0.95) == 4.0
    assert metrics.nearest_rank([math.inf], 0.5) == math.inf
    assert metrics.nearest_rank([], 0.5) is None


def _lines() -> list[dict]:
    """Sweep lines of real short welding runs: the robust law settles, a PI with a tiny
    integral gain does not within 3 s."""
    out = []
    for ctl, sets in (("rcsmflc", []), ("pid", ["controller.pid.ki=0.01"])):
        for seed in (0, 1, 2):
            scn = scenarios.load("welding-step", ["phases.0.duration_s=3", *sets], ctl, seed)
            out.append({"task": f"{ctl}-{seed}", "scenario": "welding-step", "controller": ctl,
                        "seed": seed, "robot": None, "overrides": {},
                        "result": run(scn).summary})
    return out


def test_run_settling_is_the_slowest_judged_phase_or_inf():
    """A welding run's settling is its phase's settling time; a run that never settles is
    inf, and its IAE is its phase's IAE."""
    settled, never = _lines()[0]["result"], _lines()[3]["result"]
    assert metrics.run_settling(settled) == settled["phases"][0]["settling_time_s"]
    assert never["phases"][0]["settling_time_s"] is None
    assert metrics.run_settling(never) == math.inf
    assert metrics.run_iae(settled) == pytest.approx(settled["phases"][0]["iae"], rel=1e-12)


def test_the_sweep_table_and_the_sweep_plot_report_the_same_settling():
    """For each controller the plot's settling median, p95, max and unsettled count are the
    table's (sweep.summarize), both from rcsmflc.runs.metrics: rcsmflc settles in all 3
    runs, the slow PI in none (median None: never, 3 unsettled)."""
    plot = pytest.importorskip("rcsmflc.views.plot")
    lines = _lines()
    table = sweep.summarize(lines, ["rcsmflc", "pid"])
    drawn = plot.sweep_stats(lines)
    keys = ("settling_median_s", "settling_p95_s", "settling_max_s", "unsettled")
    for ctl in ("rcsmflc", "pid"):
        assert {k: drawn[ctl][k] for k in keys} == {k: table[ctl][k] for k in keys}, ctl
    assert drawn["rcsmflc"]["unsettled"] == 0 and drawn["pid"]["unsettled"] == 3
    assert drawn["pid"]["settling_median_s"] is None
