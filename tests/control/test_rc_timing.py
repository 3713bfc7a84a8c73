"""The robust law's view of the plant's timing (:mod:`rcsmflc.control.rc_timing`): the answer
time, the lags measured, the event period and the lead, the lag fit."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rcsmflc.control import rc_timing
from rcsmflc.control.rc_params import RCParams
from rcsmflc.control.rc_timing import AnswerTime, LagFit, PlantTiming

DT = 0.01


def timing(**kw) -> PlantTiming:
    return PlantTiming(RCParams(**kw), DT, 10.0)


def test_the_answer_time_counts_the_samples_until_y_leaves_where_it_was():
    """After the first move from y = 5, y unchanged for 3 samples, then moved: the answer
    took 4 samples (a dead time of 3), and is due to be applied."""
    a = AnswerTime(True)
    a.start(5.0, 5.0)
    assert a.unmoved is False
    assert [a.watch(5.0) for _ in range(3)] == [False] * 3
    assert a.watch(5.01) and a.samples == 4 and a.due


def test_an_answer_at_the_first_sample_is_no_dead_time():
    """Any change beyond rounding answers; at the first sample nothing is due (no stretch)."""
    a = AnswerTime(True)
    a.start(5.0, 5.0)
    assert a.watch(5.0 + 1e-9) and a.samples == 1 and not a.due


def test_the_wait_for_the_answer_ends_after_answer_wait_events():
    """``keep_waiting`` holds for ``ANSWER_WAIT_EVENTS`` events, then gives up."""
    a = AnswerTime(True)
    waits = [a.keep_waiting() for _ in range(rc_timing.ANSWER_WAIT_EVENTS + 1)]
    assert waits == [True] * rc_timing.ANSWER_WAIT_EVENTS + [False]


def test_the_lead_is_lead_s_plus_the_dead_time_and_half_a_period_in_events():
    """k = (lead_s + dead time + T/2) / T: 0.1 s at T = 0.04 s is 3 events; a measured dead
    time of 0.1 s (11 samples to answer) makes it 5.5 after :meth:`raise_lead`."""
    t = timing(lead_s=0.1, event_period_s=0.04)
    assert t.m == 4 and t.k == pytest.approx(3.0)
    t.set_dead_time(11)
    t.raise_lead()
    assert t.k == pytest.approx(5.5)


def test_a_stretch_doubles_the_period_and_halves_what_counts_in_events():
    """The period doubles; the lag measured halves (at least 1 event), the lags and the fit
    restart, the lead in events is recomputed for the longer period."""
    t = timing(lead_s=0.1, event_period_s=0.04)
    t.lag_events = 6.0
    t.lags.extend([6, 6])
    t.fit.add(1.0, 1.0)
    t.stretch()
    assert (t.m, t.lag_events, len(t.lags), t.stretches) == (8, 3.0, 0, 1)
    assert t.k == pytest.approx((0.1 + 0.04) / 0.08)
    assert t.fit._prev[0] != t.fit._prev[0]  # the fit's last row forgotten (NaN)


@pytest.mark.parametrize("lag_lead,k", [(True, 4.0), (False, 3.0)])
def test_the_lead_follows_the_shortest_recent_lag(lag_lead, k):
    """Lags of 6 then 4 events make the lead 4 (``lag_lead``); off, it stays at lead_s's 3."""
    t = timing(lead_s=0.1, event_period_s=0.04, lag_lead=lag_lead)
    t.measure_lag(6, 1.0, 1.0, False)
    t.measure_lag(4, 1.0, 1.0, False)
    assert t.k == pytest.approx(k)
    assert t.lag_events == pytest.approx(max(6 * 0.9, 4))


@pytest.mark.parametrize("peak_same,stretch", [(1.0, True), (10.0, False)])
def test_a_limit_cycle_of_long_lags_asks_for_longer_events(peak_same, stretch):
    """After ``LAG_WINDOW`` lags of 6 events (>= stretch_events 5), excursions that do not
    halve (1 against 1) ask for a stretch; excursions decaying 10-fold do not."""
    t = timing(stretch_events=5)
    asks = [t.measure_lag(6, 1.0, peak_same, False) for _ in range(rc_timing.LAG_WINDOW)]
    assert asks == [False] * (rc_timing.LAG_WINDOW - 1) + [stretch]


def _first_order_means(tau_s: float, period_s: float, events: int, seed: int = 0):
    """Period means of a first-order lag y' = (2 u - y) / tau driven by random steps of u."""
    rng = np.random.default_rng(seed)
    a = math.exp(-period_s / tau_s)
    y, rows = 0.0, []
    for _ in range(events):
        u = float(rng.uniform(0.0, 10.0))
        rows.append((y, u))
        y = a * y + (1.0 - a) * 2.0 * u
    return rows


def test_the_fit_recovers_a_first_order_lag():
    """On exact period samples of a 1 s lag at T = 0.04 s the fit's lag is 1 s."""
    fit = LagFit()
    for y, u in _first_order_means(1.0, 0.04, 60):
        fit.add(y, u)
    assert fit.lag_s(0.04, 10.0) == pytest.approx(1.0, rel=1e-6)


def test_the_fit_gives_its_lag_only_beyond_the_length_asked():
    """``beyond_s``: the 1 s lag (with half a 0.04 s period, 1.02 s) is given where asked for
    a lag beyond 1.0 s, and is None where asked for one beyond 1.05 s."""
    fit = LagFit()
    for y, u in _first_order_means(1.0, 0.04, 60):
        fit.add(y, u)
    assert fit.lag_s(0.04, 10.0, beyond_s=1.0) == pytest.approx(1.0, rel=1e-6)
    assert fit.lag_s(0.04, 10.0, beyond_s=1.05) is None


def test_the_fit_is_not_believed_on_too_few_events_or_an_unmoved_input():
    """Fewer than ``LAG_ID_MIN_EVENTS`` rows, or u held still, give no lag."""
    fit = LagFit()
    for y, u in _first_order_means(1.0, 0.04, rc_timing.LAG_ID_MIN_EVENTS):
        fit.add(y, u)
    assert fit.lag_s(0.04, 10.0) is None  # one row short: the first pair has no successor
    still = LagFit()
    for j in range(40):
        still.add(1.0 - 0.5 ** j, 3.0)
    assert still.lag_s(0.04, 10.0) is None


@pytest.mark.parametrize("tau_s,raised", [(1.0, True), (0.2, False)])
def test_a_fitted_lag_replaces_the_lead_only_where_it_is_decisively_longer(tau_s, raised):
    """A 1 s lag against a 0.1 s lead (beyond ``LAG_ID_RATIO``) raises the lead, capped at
    ``LAG_ID_CAP`` times it; a 0.2 s lag (within the ratio) leaves it."""
    t = timing(lead_s=0.1, event_period_s=0.04)
    k = t.k
    for y, u in _first_order_means(tau_s, 0.04, 60):
        t.fit.add(y, u)
    t.adopt_fitted_lag()
    cap_s = rc_timing.LAG_ID_CAP * k * 0.04
    assert t.fit_lag_s == (pytest.approx(cap_s) if raised else 0.0)
    assert (t.k > k) is raised
