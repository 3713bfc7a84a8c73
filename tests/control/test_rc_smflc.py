"""RC-SMFLC, Section 4: rules R1-R4 and the paper-faithful law (shift by delta, narrowing).

The faithful law is driven with hand-made measurement sequences (``y_d = 0`` so ``e = y``),
through :func:`rcsmflc.control.base.make` exactly as the runner builds it.  "The input in
effect" at sample k is the controller's output of sample k-1 (``u0`` at k = 0): the value the
plant was driven with when the measurement of sample k was taken.
"""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from rcsmflc.control import base as controllers
from rcsmflc.control import rc_timing
from rcsmflc.control.rc_core import next_mode

DT = 0.02
U_MIN, U_MAX = 0.0, 10.0


def faithful(**params):
    return controllers.make("rcsmflc-faithful", params, DT, U_MIN, U_MAX)


def drive(ctl, errors):
    """Feed ``e = y - 0`` samples; returns (inputs in effect, outputs, state after each)."""
    in_effect, outputs, states = [], [], []
    for e in errors:
        in_effect.append(ctl.u)
        outputs.append(ctl.update(e, 0.0, 0.0, 0))
        states.append((ctl.universe_lo, ctl.universe_hi, ctl.delta, ctl.crossings, ctl.mode))
    return in_effect, outputs, states


# -- R1-R4 -------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "mode,s_sign,expected",
    [
        (+1, -1, +1),  # R1: increasing and converging -> keep increasing
        (-1, -1, -1),  # R2: decreasing and converging -> keep decreasing
        (+1, +1, -1),  # R3: increasing and diverging -> decrease
        (-1, +1, +1),  # R4: decreasing and diverging -> increase
        (+1, 0, +1),   # s = 0 carries no information: keep
        (-1, 0, -1),
    ],
)
def test_next_mode_transition_table(mode, s_sign, expected):
    """next_mode(mode, sign(e*edot)): s < 0 keeps the mode, s > 0 reverses it, s = 0 keeps."""
    assert next_mode(mode, s_sign) == expected


# -- faithful law: narrowing at a crossing --------------------------------------------------------
def test_faithful_narrows_to_the_inputs_either_side_of_a_crossing():
    """At a crossing of e = 0 the universe becomes [min, max] of the inputs in effect at the
    last sample before and the first sample after it, delta = width / n, crossings + 1."""
    n = 7
    ctl = faithful(u0=5.0, n_subsets=n)
    assert (ctl.universe_lo, ctl.universe_hi) == (U_MIN, U_MAX)
    # e < 0 and shrinking (converging, u keeps increasing), then e jumps past 0.
    errors = [-3.0, -2.0, -1.0, 0.5]
    in_effect, _, states = drive(ctl, errors)
    k = 3  # the crossing sample
    lo, hi, delta, crossings, _ = states[k]
    want_lo, want_hi = sorted((in_effect[k - 1], in_effect[k]))
    assert in_effect[k - 1] != in_effect[k]
    assert lo == pytest.approx(want_lo, abs=1e-12)
    assert hi == pytest.approx(want_hi, abs=1e-12)
    assert delta == pytest.approx((hi - lo) / n, abs=1e-15)
    assert crossings == 1
    assert [s[3] for s in states[:k]] == [0, 0, 0]


def test_faithful_narrows_again_on_the_way_back():
    """A second crossing (e > 0 back to e < 0) narrows again to the inputs either side of it,
    inside the first bracket, with delta = width / n and crossings == 2."""
    n = 5
    ctl = faithful(u0=5.0, n_subsets=n)
    # up to the top edge, cross (-> decrease), converge on e > 0, cross back
    errors = [-3.0, -2.0, 1.0, 0.8, -0.5]
    in_effect, _, states = drive(ctl, errors)
    crossing_samples = [k for k in range(1, len(errors)) if errors[k] * errors[k - 1] < 0]
    assert crossing_samples == [2, 4]
    first = states[2]
    for count, k in enumerate(crossing_samples, start=1):
        lo, hi, delta, crossings, _ = states[k]
        want_lo, want_hi = sorted((in_effect[k - 1], in_effect[k]))
        assert lo == pytest.approx(want_lo, abs=1e-12)
        assert hi == pytest.approx(want_hi, abs=1e-12)
        assert delta == pytest.approx((hi - lo) / n, abs=1e-15)
        assert crossings == count
        assert in_effect[k - 1] != in_effect[k]
    lo2, hi2 = states[4][:2]
    assert first[0] - 1e-12 <= lo2 < hi2 <= first[1] + 1e-12


def test_faithful_degenerate_bracket_keeps_a_positive_width():
    """When the same input was in effect on both sides of a crossing, the faithful universe
    is a tiny interval (1e-9 of the actuator range) centred on it, so delta stays > 0."""
    ctl = faithful(u0=5.0, n_subsets=5)
    # to the top edge (u pinned at c_n), cross, diverge (back up to c_n), hold, cross back
    errors = [-3.0, -2.0, 1.0, 2.0, 1.5, 1.0, -0.5]
    in_effect, _, states = drive(ctl, errors)
    assert in_effect[5] == in_effect[6]
    lo, hi, delta, crossings, _ = states[6]
    assert crossings == 2
    assert hi - lo == pytest.approx(1e-9 * (U_MAX - U_MIN), rel=1e-6)
    assert 0.5 * (lo + hi) == pytest.approx(in_effect[6], abs=1e-12)
    assert delta > 0


def test_faithful_universe_unchanged_without_crossing():
    """Without a sign change of e the faithful universe stays the actuator range."""
    ctl = faithful(u0=2.0, n_subsets=7)
    _, _, states = drive(ctl, [-5.0, -4.0, -4.5, -3.0, -3.5])
    assert all(s[:2] == (U_MIN, U_MAX) and s[3] == 0 for s in states)


# -- faithful law: one subset per sample ---------------------------------------------------------
@given(n=st.integers(2, 15), t=st.floats(0.0, 1.0), direction=st.sampled_from([1, -1]),
       steps=st.integers(1, 20))
def test_faithful_moves_u_by_exactly_delta_per_sample(n, t, direction, steps):
    """Faithful law, converging error (R1/R2 keep the mode): each sample moves u by exactly
    direction * delta while the input in effect is between operating points."""
    delta = (U_MAX - U_MIN) / n
    c = [U_MIN + (i + 0.5) * delta for i in range(n)]
    # between operating points for the direction: [c_1, c_{n-1}] up, [c_2, c_n] down
    a, b = (c[0], c[n - 2]) if direction > 0 else (c[1], c[n - 1])
    u0 = a + t * (b - a)
    ctl = faithful(u0=u0, n_subsets=n, initial_mode=direction)
    # error on the side that keeps this direction and shrinking: e * edot < 0 every sample
    sign = -direction
    errors = [sign * (100.0 - k) for k in range(steps)]
    in_effect, outputs, states = drive(ctl, errors)
    checked = 0
    for u_in, u_out, st_ in zip(in_effect, outputs, states):
        assert st_[4] == direction
        if a - 1e-12 <= u_in <= b + 1e-12:
            assert abs(u_out - (u_in + direction * delta)) <= 1e-12 * max(1.0, U_MAX)
            checked += 1
    assert checked >= 1


def test_faithful_reverses_on_divergence():
    """Faithful law: a diverging sample (e*edot > 0, R3) makes the next move -delta."""
    n = 7
    delta = (U_MAX - U_MIN) / n
    ctl = faithful(u0=5.0, n_subsets=n)
    in_effect, outputs, states = drive(ctl, [-1.0, -2.0])  # |e| grows: diverging
    assert outputs[0] == pytest.approx(in_effect[0] + delta, abs=1e-12)  # initial direction
    assert states[1][4] == -1
    assert outputs[1] == pytest.approx(in_effect[1] - delta, abs=1e-12)


def test_faithful_counts_one_event_per_sample():
    """The faithful law acts at every sample: events == number of updates."""
    ctl = faithful(u0=5.0)
    drive(ctl, [-3.0, -2.0, 1.0, 2.0, -1.0])
    assert ctl.events == 5


# -- the robust law's remedies (unit level; on real physics in tests/test_rc_robust.py) --------
def robust(**params):
    return controllers.make("rcsmflc", params, 0.01, U_MIN, U_MAX)


@pytest.mark.parametrize("anti_windup, moves", [(True, False), (False, True)])
def test_robust_holds_u_while_the_actuator_saturates_that_way(anti_windup, moves):
    """Anti-windup: while the actuator reports saturation in the direction of the current mode,
    the robust law holds u instead of pushing it further (and does push without the remedy)."""
    ctl = robust(u0=5.0, anti_windup=anti_windup, event_period_s=0.01)
    u_before = ctl.u
    for _ in range(20):  # output far below the set-point and getting no closer: keep increasing
        ctl.update(0.0, 100.0, 0.0, saturation=+1)
    assert (ctl.u > u_before) is moves


def test_robust_widens_its_search_while_the_prediction_does_not_shrink():
    """Exponential search: a predicted error that keeps its sign without shrinking doubles
    delta at every event after the first (0.01 -> 0.64 in 7 events), so u travels 17x as far
    as with expand_factor = 1 (1.275 against 0.075).  (No plant answers here: the wait for
    the first move's answer, answer_stretch, is off.)"""
    kw = dict(u0=0.0, event_period_s=0.01, universe_lo=0.0, universe_hi=0.07,
              answer_stretch=False)
    ctl, flat = robust(**kw), robust(expand_factor=1.0, **kw)
    for _ in range(7):
        ctl.update(0.0, 100.0, 0.0, 0)  # a constant error: sigma never shrinks
        flat.update(0.0, 100.0, 0.0, 0)
    assert ctl.expansions == 6
    assert ctl.delta == pytest.approx(0.01 * 2 ** 6, rel=1e-9)
    assert ctl.u > 15 * flat.u


def test_robust_waits_for_the_first_moves_answer_then_searches_on_without_it():
    """After its first move the law makes no second one while the output has not moved at
    all (a dead time: the error says nothing yet of the law's action), for at most
    ANSWER_WAIT_EVENTS events; an output that never answers is then searched as before,
    widening at every event, and nothing is stretched."""
    ctl = robust(u0=0.0, event_period_s=0.01, universe_lo=0.0, universe_hi=0.07)
    ctl.update(0.0, 100.0, 0.0, 0)  # the first event: the first move
    first = ctl.u
    assert first > 0.0
    for _ in range(rc_timing.ANSWER_WAIT_EVENTS):
        ctl.update(0.0, 100.0, 0.0, 0)
    assert ctl.u == first and ctl.expansions == 0
    for _ in range(3):
        ctl.update(0.0, 100.0, 0.0, 0)
    assert ctl.u > first and ctl.expansions >= 2
    assert ctl.answer_samples == 0 and ctl.stretches == 0


def _first_order(ctl, tau_s, gain, y_d, steps, dt=0.01):
    """Drive ``ctl`` on y' = (gain u - y) / tau; returns the errors and the crossings seen."""
    y = 0.0
    errs, cross = [], []
    for _ in range(steps):
        u = ctl.update(y, y_d, 0.0, 0)
        y += dt / tau_s * (gain * u - y)
        errs.append(y - y_d)
        cross.append(ctl.crossings)
    return errs, cross


def test_robust_brackets_u_star_before_the_error_crosses_zero():
    """The lead of sigma = e + H edot: on a first-order lag of time constant H the law's
    first crossing (narrowing) comes while e is still below the set-point, where the paper's
    e = 0 crossing (lead_s = 0) comes only after e has overshot."""
    for lead_s, before in ((0.3, True), (0.0, False)):
        ctl = robust(u0=0.0, event_period_s=0.05, lead_s=lead_s)
        errs, cross = _first_order(ctl, 0.3, 8.0, 60.0, 1500)
        k = cross.index(1)
        first_e_crossing = next(i for i, e in enumerate(errs) if e > 0)
        assert (k < first_e_crossing) is before, (lead_s, k, first_e_crossing)


def test_robust_converges_on_a_first_order_lag_without_overshooting_much():
    """On y' = (8 u - y) / 0.3 s from rest to y_d = 60 (u* = 7.5) the law settles within
    0.1 % of the set-point and its output overshoots by less than 5 %."""
    ctl = robust(u0=0.0, event_period_s=0.05, lead_s=0.3)
    errs, _ = _first_order(ctl, 0.3, 8.0, 60.0, 3000)
    assert max(abs(e) for e in errs[-200:]) < 0.06
    assert max(errs) < 3.0


@pytest.mark.parametrize("interpolate", [True, False])
def test_robust_spreads_each_event_over_its_samples(interpolate):
    """Interpolation: between events u changes at every sample by equal increments that add
    up to the event's step; without it u jumps at the event and is held."""
    ctl = robust(u0=5.0, event_period_s=0.05, interpolate=interpolate)
    us = [ctl.update(0.0, 100.0, 0.0, 0) for _ in range(10)]  # events at samples 5 and 10
    diffs = [b - a for a, b in zip(us[4:8], us[5:9])]  # within the second period
    if interpolate:
        assert all(d > 0 for d in diffs) and max(diffs) - min(diffs) < 1e-12
    else:
        assert diffs == [0.0] * 4
