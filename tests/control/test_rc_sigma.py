"""The robust law's predicted sliding variable (:class:`~rcsmflc.control.rc_sigma.SigmaPredictor`)."""

from __future__ import annotations

import pytest

from rcsmflc.control.rc_sigma import SigmaPredictor


def test_the_first_event_predicts_its_mean_error():
    """With no rate yet, sigma is ebar itself, judged on its own standard error."""
    pred = SigmaPredictor(3.0, 0.125)
    assert pred.predict(2.0, 0.1, 10.0, 0.0) == (2.0, 1)
    pred = SigmaPredictor(3.0, 0.125)
    assert pred.predict(0.2, 0.1, 10.0, 0.0) == (0.2, 0)  # within 3 standard errors


def test_sigma_is_the_error_the_lead_ahead():
    """Sigma = ebar + k (ebar - ebar_prev): the diagonal e + H edot with H = k events."""
    pred = SigmaPredictor(3.0, 0.0)
    pred.predict(-4.0, 0.0, 4.0, 0.0)
    sigma, side = pred.predict(-3.0, 0.0, 4.0, 0.0)
    assert sigma == pytest.approx(-3.0 + 4.0 * 1.0)
    assert side == 1  # the error shrinks fast enough to overshoot: predicted above y_d


@pytest.mark.parametrize("sigma,sem,y_d_abs,side", [
    (1.0, 0.3, 0.0, 1), (-1.0, 0.3, 0.0, -1), (0.5, 0.3, 0.0, 0),  # beyond / within 3 sem
    (1e-13, 0.0, 1.0, 0), (1e-11, 0.0, 1.0, 1),  # noise-free: beyond rounding of |y_d| only
])
def test_judge_counts_sigma_beyond_the_noise_and_rounding(sigma, sem, y_d_abs, side):
    """The side is +-1 only beyond ``noise_sigmas`` standard errors and 1e-12 |y_d|."""
    assert SigmaPredictor(3.0, 0.0).judge(sigma, sem, y_d_abs) == side


def _standing(pred, events, ebar=10.0, sem=0.2, lead=32.0):
    return [pred.predict(ebar, sem, lead, 0.0) for _ in range(events)]


def test_a_rate_lost_in_noise_is_read_again_over_a_span_of_the_lead():
    """Behind a lead of 32 events a standing error of 10 (sem 0.2) is within the one-event
    threshold (3 x 9.2), but over a span of 32/8 = 4 events (threshold 3 x 2.4) it counts;
    with ``rate_span_frac = 0`` it never does."""
    assert _standing(SigmaPredictor(3.0, 0.125), 6)[-1] == (10.0, 1)
    assert all(side == 0 for _, side in _standing(SigmaPredictor(3.0, 0.0), 6)[1:])


def test_forget_empties_the_span():
    """After :meth:`forget` (a new event period) the span needs new events again."""
    pred = SigmaPredictor(3.0, 0.125)
    _standing(pred, 6)
    pred.forget()
    assert _standing(pred, 1)[0][1] == 0
