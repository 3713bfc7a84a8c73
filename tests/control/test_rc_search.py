"""The robust law's bracket search (:class:`~rcsmflc.control.rc_search.BracketSearch`)."""

from __future__ import annotations

import pytest

from rcsmflc.control.rc_params import RCParams
from rcsmflc.control.rc_search import BracketSearch

N = 7
RANGE = 10.0


def search(sigma_prev: float = 5.0, **kw) -> BracketSearch:
    """A search that has seen sigma = ``sigma_prev`` above 0 once, its lag measured."""
    s = BracketSearch(RCParams(n_subsets=N, **kw), RANGE)
    s.side, s.sigma_prev = 1, sigma_prev
    return s


def test_a_change_of_side_is_a_crossing_that_ends_the_excursion():
    """The first side seen and the same side again are no crossing; a change is: no step,
    the excursion's peak moves to ``peak_last``, the count since restarts and the lag of
    the crossing is open."""
    s = BracketSearch(RCParams(), RANGE)
    assert s.step(3.0, 1, 3.0, 0.0, 0.1, False, 1.0) is None and not s.crossed
    assert s.step(2.0, 1, 5.0, 0.0, 0.1, False, 1.0) is not None and not s.crossed
    assert s.since == 2 and s.peak == 5.0
    assert s.step(-1.0, -1, 1.0, 0.0, 0.1, False, 1.0) is None and s.crossed
    assert (s.peak_last, s.peak, s.since, s.lag_open) == (5.0, 0.0, 0, True)


def test_sigma_turning_back_after_a_crossing_is_the_lag_answered_once():
    """After a crossing, the first event where |sigma| shrinks sets ``answered`` (the events
    since are the plant's lag); the next shrinking event does not."""
    s = search()
    s.step(-4.0, -1, -4.0, 0.0, 0.1, False, 1.0)  # crossing
    s.step(-5.0, -1, -5.0, 0.0, 0.1, False, 1.0)  # growing: not answered yet
    assert not s.answered
    s.step(-3.0, -1, -3.0, 0.0, 0.1, False, 1.0)
    assert s.answered and s.since == 2
    s.step(-2.0, -1, -2.0, 0.0, 0.1, False, 1.0)
    assert not s.answered


def test_progress_lands_by_a_fraction_of_the_secant_step():
    """Sigma shrinking from 5 to 4 after a step of 0.1: the step that would land sigma on 0
    is 0.4, ``landing`` = 0.1 of it is 0.04, within [delta / 2, 2 delta] of delta = 0.03;
    a secant step beyond 2 delta is cut to it."""
    s = search()
    s.moved = 0.1
    assert s.step(4.0, 1, 4.0, 0.0, 0.03, False, 1.0) == pytest.approx(0.04)
    s = search(sigma_prev=401.0)
    s.moved = 0.1
    assert s.step(400.0, 1, 4.0, 0.0, 0.03, False, 1.0) == pytest.approx(0.06)


def test_no_progress_widens_the_search():
    """Sigma not shrinking (after the plant's lag) doubles delta and counts an expansion."""
    s = search(sigma_prev=4.0)
    s.since = 5
    assert s.step(4.0, 1, 4.0, 0.0, 0.03, False, 1.0) == pytest.approx(0.06)
    assert s.expansions == 1


@pytest.mark.parametrize("ebar,refractory,want", [
    (1.0, True, 0.03),   # within the lag after the crossing: wait, delta kept
    (1.0, False, 0.06),  # lag_refractory off: widened
    (9.0, True, 0.06),   # error beyond twice the last excursion's peak: a new disturbance
])
def test_the_search_waits_out_the_lag_of_the_last_crossing(ebar, refractory, want):
    """No progress 1 event after a crossing, lag 3 events, last excursion's peak 4: delta
    is kept while the plant has not answered, unless the wait is off or the error outgrew
    the last excursion."""
    s = search(sigma_prev=4.0, lag_refractory=refractory)
    s.peak_last = 4.0
    assert s.step(4.0, 1, ebar, 0.0, 0.03, False, 3.0) == pytest.approx(want)


def test_delta_stays_between_its_floor_and_the_range_over_n():
    """The step is at least ``min_delta_frac`` of the range and at most range / n."""
    s = search(sigma_prev=4.0, min_delta_frac=1e-3)
    s.since = 5
    assert s.step(4.0, 1, 4.0, 0.0, 1e-9, False, 1.0) == pytest.approx(1e-3 * RANGE)
    assert s.step(4.0, 1, 4.0, 0.0, 5.0, False, 1.0) == pytest.approx(RANGE / N)
