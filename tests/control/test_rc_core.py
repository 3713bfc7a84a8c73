"""The paper's core shared by both RC-SMFLC laws (:mod:`rcsmflc.control.rc_core`): the
universe in n subsets, the narrowing of eq. (44) and one inference of eq. (45)."""

from __future__ import annotations

import pytest

from rcsmflc.control import base as controllers
from rcsmflc.control.fuzzy import infer_shift
from rcsmflc.control.rc_core import RCCore

U_MIN, U_MAX = 0.0, 10.0


@pytest.fixture(params=["rcsmflc", "rcsmflc-faithful"])
def law(request):
    """Each law built on the core, at u0 = 5 on [0, 10]."""
    return controllers.make(request.param, {"u0": 5.0, "n_subsets": 5}, 0.01, U_MIN, U_MAX)


def test_both_laws_share_the_core(law):
    """Both registered RC-SMFLC laws are the core's subclasses."""
    assert isinstance(law, RCCore)


def test_narrowing_is_the_bracket_widened_by_the_margin(law):
    """Eq. (44): the universe becomes [u_a, u_b] (in either order) widened by the margin of
    its width on each side, delta = width / n, and the crossing is counted."""
    crossings = law.crossings
    law._narrow(6.0, 4.0, 0.5, 0.0)
    assert (law.universe_lo, law.universe_hi) == (3.0, 7.0)
    assert law.delta == pytest.approx(4.0 / 5)
    assert law.crossings == crossings + 1


def test_a_degenerate_bracket_keeps_the_least_width(law):
    """Equal values either side give a universe of ``min_width`` centred on them."""
    law._narrow(2.0, 2.0, 0.5, 1e-3)
    assert law.universe_hi - law.universe_lo == pytest.approx(1e-3)
    assert 0.5 * (law.universe_lo + law.universe_hi) == pytest.approx(2.0)


def test_a_universe_past_a_limit_is_shifted_inside_with_its_width(law):
    """``_fit`` moves [8, 12] to [6, 10] (the width kept) and clips one wider than the range
    to the range itself."""
    assert law._fit(8.0, 12.0) == (6.0, 10.0)
    assert law._fit(-5.0, 20.0) == (U_MIN, U_MAX)


def test_one_shift_is_eq_45s_inference_and_counts_an_event(law):
    """``_shift`` returns :func:`infer_shift` on the present universe and counts one event."""
    law._set_universe(2.0, 7.0)
    events = law.events
    want = infer_shift(law.u, 2.0, 7.0, 5, -1, "triangular", 0.6)
    assert law._shift(-1) == want
    assert want == pytest.approx(law.u - 1.0)  # between operating points: one subset down
    assert law.events == events + 1
