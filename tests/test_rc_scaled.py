"""rcsmflc-scaled on the real rover: each of its mechanisms matters (fails with it turned off).

Every run is the shipped rover-uphill (flat, +5 %, +10 %) in MuJoCo with the law's defaults but
the one mechanism switched off; the figures compared are those of the graded phases.
"""

from __future__ import annotations

import pytest

from rcsmflc import scenario as scenarios
from rcsmflc.runner import run


def _graded(sets: list[str]) -> list[dict]:
    res = run(scenarios.load("rover-uphill", sets, "rcsmflc-scaled"))
    assert res.summary["converged"]
    return res.summary["phases"][1:]


@pytest.fixture(scope="module")
def default_phases() -> list[dict]:
    return _graded([])


def test_interpolation_spreads_each_step_and_halves_the_control_tv(default_phases):
    """Spreading each event's change of F_RC over the period's physics steps (interpolate)
    cuts the graded phases' control TV by more than half (measured 37.6 / 31.0 N against
    94.9 / 93.6 N in steps), at an IAE within 20 %."""
    stepped = _graded(["controller.interpolate=false"])
    for a, b in zip(default_phases, stepped):
        assert a["control_tv"] < 0.5 * b["control_tv"]
        assert a["iae"] < 1.2 * b["iae"]


def test_the_gain_search_lowers_the_iae_of_each_grade(default_phases):
    """The exponential search on the step's gain kappa (expand_factor > 1) lowers each graded
    phase's IAE by more than 15 % against a kappa that never grows or shrinks (measured 0.033 /
    0.044 against 0.045 / 0.053 m)."""
    fixed = _graded(["controller.expand_factor=1"])
    for a, b in zip(default_phases, fixed):
        assert a["iae"] < 0.85 * b["iae"]


def test_the_overshoot_cut_keeps_the_gain_from_limit_cycling(default_phases):
    """Without cutting kappa on an overshoot (overshoot_ratio so large it never fires), the
    growing gain limit-cycles: the +10 % phase's IAE and control TV are over 5x the default's
    (measured 0.67 m and 456 N against 0.044 m and 31 N)."""
    uncut = _graded(["controller.overshoot_ratio=10"])
    assert uncut[1]["iae"] > 5 * default_phases[1]["iae"]
    assert uncut[1]["control_tv"] > 5 * default_phases[1]["control_tv"]
