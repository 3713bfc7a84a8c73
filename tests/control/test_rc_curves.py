"""The robust law on set-points that curve (issue 29, 2): welding-parabola (eight ramps of
growing slope, 0 -> 80 K/s, then a hold) and welding-sine (40 +- 30 K/s over one 10 s period,
then a hold), and the drift learnt per unit of set-point change (``ramp_gain``)."""

from __future__ import annotations

import pytest

from rcsmflc.runs import scenario as scenarios
from rcsmflc.runs.runner import run

#: the set-point's range of each curve, K/s
RANGE = {"welding-parabola": 80.0, "welding-sine": 60.0}


def _phases(name: str, sets=()) -> list[dict]:
    return run(scenarios.load(name, list(sets), "rcsmflc")).summary["phases"]


def _worst_pct(name: str, sets=()) -> float:
    return max(100.0 * p["final_abs_error"] / RANGE[name] for p in _phases(name, sets)
               if p["name"] != "hold")


@pytest.mark.parametrize("name", sorted(RANGE))
def test_curves_end_every_phase_within_1_percent_and_the_hold_settles(name):
    """With the defaults every phase of both curves ends within 1 % of the set-point's range
    (measured 0.37 % at worst on the parabola, its third ramp; 0.77 % at the sine's end, at
    full slope), and the hold after each settles (2 % band)."""
    for p in _phases(name):
        assert p["final_abs_error"] <= 0.01 * RANGE[name], p["name"]
        if p["name"] == "hold":
            assert p["settling_time_s"] is not None


@pytest.mark.parametrize("name,off_pct", [("welding-parabola", 1.0), ("welding-sine", 2.0)])
def test_the_drift_per_set_point_change_is_what_follows_a_curve(name, off_pct):
    """A drift learnt per event (ramp_gain off) lags a slope that changes at every event:
    the parabola's last ramp ends 1.57 % of the range behind and the sine 4.7 %; learnt per
    unit of set-point change, 0.37 % and 0.77 % at worst."""
    assert _worst_pct(name) <= 1.0
    assert _worst_pct(name, ["controller.ramp_gain=false"]) > off_pct
