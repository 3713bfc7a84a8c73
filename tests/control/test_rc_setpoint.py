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


def test_the_gain_on_a_constant_change_is_the_mean_move_per_event():
    """``ramp_gain`` on a ramp (the same set-point change every event): the same drifts as
    the mean of the moves per event (at weight 0.5, 0.5, 0.75, ...), the gain the drift per
    unit of change."""
    ramp = SetpointDrift(0.5, ramp_gain=True)
    drifts = []
    for _ in range(20):
        ramp.set_step(2.0)
        ramp.learn(1.0)
        drifts.append(ramp.drift)
    assert drifts[:2] == pytest.approx([0.5, 0.75])
    assert ramp.gain == pytest.approx(0.5, abs=1e-5)


def test_the_gain_follows_a_growing_change_at_once():
    """A change that grows each event with a fixed gain (moves = 0.3 x change): once learnt,
    the drift is the gain times this event's change, not a mean that lags it."""
    ramp = SetpointDrift(0.2, ramp_gain=True)
    for k in range(1, 200):
        ramp.set_step(0.01 * k)
        ramp.learn(0.3 * 0.01 * k)
    ramp.set_step(5.0)
    assert ramp.drift == pytest.approx(1.5, rel=1e-6)


def test_a_crest_neither_divides_by_zero_nor_throws_the_gain():
    """A change through 0 (a sine's crest): no change learns nothing; a tiny one is
    normalised by the mean square of the past changes, so a move of noise barely moves the
    gain."""
    ramp = SetpointDrift(0.5, ramp_gain=True)
    for _ in range(10):
        ramp.set_step(1.0)
        ramp.learn(0.4)
    gain = ramp.gain
    ramp.set_step(0.0)
    ramp.learn(0.1)
    assert ramp.gain == gain and ramp.drift == 0.0
    ramp.set_step(1e-6)
    ramp.learn(0.1)
    assert ramp.gain == pytest.approx(gain, abs=1e-6)


def test_forget_clears_the_drift_and_keeps_its_gain():
    """The set-point holds: the drift is 0; the gain (the plant's) is kept for the next ramp,
    and a change of a rounding error then learns nothing from a move."""
    ramp = SetpointDrift(0.5, ramp_gain=True)
    for _ in range(10):
        ramp.set_step(1.0)
        ramp.learn(0.4)
    gain = ramp.gain
    ramp.forget()
    assert ramp.drift == 0.0 and ramp.gain == gain
    ramp.set_step(7e-15)
    ramp.learn(0.1)
    assert ramp.gain == pytest.approx(gain, abs=1e-12)
    ramp.set_step(2.0)
    assert ramp.drift == pytest.approx(2.0 * gain)
