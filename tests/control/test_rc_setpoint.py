"""The robust law on a moving set-point (:class:`~rcsmflc.control.rc_setpoint.SetpointDrift`)."""

from __future__ import annotations

import pytest

from rcsmflc.control import rc_setpoint
from rcsmflc.control.rc_setpoint import SetpointDrift


def test_the_drift_learns_the_mean_move_per_event():
    """An exponential mean of the law's moves: at weight 0.5, moves of 1 give 0.5, 0.75, ..."""
    ramp = SetpointDrift(0.5)
    drifts = []
    for _ in range(20):
        ramp.learn(1.0)
        drifts.append(ramp.drift)
    assert drifts[:2] == [0.5, 0.75]
    assert drifts[-1] == pytest.approx(1.0, abs=1e-5)


def test_the_lead_taken_back_is_the_drift_times_the_lead_in_events():
    """A drift of 0.2 per event behind a lead of 3.5 events built a lead of 0.7 in u."""
    ramp = SetpointDrift(1.0)
    ramp.learn(0.2)
    assert ramp.lead(3.5) == pytest.approx(0.7)


def test_a_doubled_event_period_doubles_the_drift_per_event():
    """The same rate of u: twice the move per event."""
    ramp = SetpointDrift(1.0)
    ramp.learn(0.3)
    ramp.stretch()
    assert ramp.drift == pytest.approx(0.6)


def test_events_stretched_for_a_dead_time_keep_the_drifts_time_constant(monkeypatch):
    """Events 4x longer make the weight per event 4x (at most 1); with
    ``DRIFT_KEEPS_SECONDS`` off the weight per event is kept."""
    ramp = SetpointDrift(0.02)
    ramp.keep_seconds(16, 4)
    assert ramp.weight == pytest.approx(0.08)
    ramp.keep_seconds(4000, 4)
    assert ramp.weight == 1.0
    monkeypatch.setattr(rc_setpoint, "DRIFT_KEEPS_SECONDS", False)
    ramp = SetpointDrift(0.02)
    ramp.keep_seconds(16, 4)
    assert ramp.weight == 0.02
