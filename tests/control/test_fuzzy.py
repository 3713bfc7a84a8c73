"""Fuzzy inference of eq. (45): the shift rule base, membership degrees, defuzzification.

Tolerances "to 1e-12" are relative to the universe's magnitude, ``1e-12 * max(1, |lo|, |hi|)``:
the arithmetic runs on centres ``lo + (i + 1/2) delta``, so a few ulps of ``lo`` are the
floor of any float comparison.
"""

from __future__ import annotations

import math

import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from rcsmflc.control.fuzzy import (
    Partition,
    defuzzify,
    infer_shift,
    membership_degrees,
    shift_rule_outputs,
)

LO = st.floats(min_value=-1e3, max_value=1e3, allow_nan=False, allow_infinity=False)
WIDTH = st.floats(min_value=1e-3, max_value=1e3, allow_nan=False, allow_infinity=False)
N = st.integers(min_value=2, max_value=15)
FRAC = st.floats(min_value=0.0, max_value=1.0)
DIRECTION = st.sampled_from([1, -1])
SHAPE = st.sampled_from(["triangular", "gaussian"])


def tol(lo: float, hi: float) -> float:
    return 1e-12 * max(1.0, abs(lo), abs(hi))


def centres(lo: float, hi: float, n: int) -> list[float]:
    d = (hi - lo) / n
    return [lo + (i + 0.5) * d for i in range(n)]


@given(lo=LO, width=WIDTH, n=N, t=FRAC)
def test_triangular_increase_is_u_plus_delta_between_operating_points(lo, width, n, t):
    """Triangular increase rule base: infer_shift(u) == u + delta for u in [c_1, c_{n-1}]."""
    hi = lo + width
    assume(hi > lo)
    c = centres(lo, hi, n)
    u = c[0] + t * (c[n - 2] - c[0])
    delta = (hi - lo) / n
    assert abs(infer_shift(u, lo, hi, n, +1) - (u + delta)) <= tol(lo, hi)


@given(lo=LO, width=WIDTH, n=N, t=FRAC)
def test_triangular_decrease_is_u_minus_delta_between_operating_points(lo, width, n, t):
    """Triangular decrease rule base: infer_shift(u) == u - delta for u in [c_2, c_n]."""
    hi = lo + width
    assume(hi > lo)
    c = centres(lo, hi, n)
    u = c[1] + t * (c[n - 1] - c[1])
    delta = (hi - lo) / n
    assert abs(infer_shift(u, lo, hi, n, -1) - (u - delta)) <= tol(lo, hi)


@given(lo=LO, width=WIDTH, n=N, direction=DIRECTION,
       u=st.floats(min_value=-3e3, max_value=3e3, allow_nan=False))
def test_fast_triangular_path_equals_generic_inference(lo, width, n, direction, u):
    """The unrolled triangular infer_shift equals defuzzify(membership_degrees, shift rules)."""
    hi = lo + width
    assume(hi > lo)
    delta = (hi - lo) / n
    generic = defuzzify(membership_degrees(u, lo, delta, n, "triangular"),
                        shift_rule_outputs(centres(lo, hi, n), direction))
    assert abs(infer_shift(u, lo, hi, n, direction, "triangular") - generic) <= tol(lo, hi)


@given(lo=LO, width=WIDTH, n=N, direction=DIRECTION, a=FRAC, b=FRAC,
       sigma_factor=st.floats(min_value=0.2, max_value=2.0))
def test_gaussian_inference_is_monotone_non_decreasing(lo, width, n, direction, a, b,
                                                       sigma_factor):
    """Gaussian inference: u1 <= u2 implies infer_shift(u1) <= infer_shift(u2)."""
    hi = lo + width
    assume(hi > lo)
    # u over the universe and half a width beyond each edge (the clamped shoulders)
    u1, u2 = sorted((lo - 0.5 * width + 2.0 * width * a, lo - 0.5 * width + 2.0 * width * b))
    f1 = infer_shift(u1, lo, hi, n, direction, "gaussian", sigma_factor)
    f2 = infer_shift(u2, lo, hi, n, direction, "gaussian", sigma_factor)
    assert f1 <= f2 + tol(lo, hi)


@given(lo=LO, width=WIDTH, n=N, t=st.floats(min_value=-2.0, max_value=3.0))
def test_triangular_degrees_are_a_partition_of_unity(lo, width, n, t):
    """Triangular membership degrees lie in [0, 1] and sum to 1 (inside and outside)."""
    hi = lo + width
    assume(hi > lo)
    mu = Partition(lo, hi, n).degrees(lo + t * width)
    assert len(mu) == n
    assert all(0.0 <= m <= 1.0 for m in mu)
    assert math.isclose(sum(mu), 1.0, rel_tol=0.0, abs_tol=1e-12)


@given(lo=LO, width=WIDTH, n=N, far=st.floats(min_value=1.0, max_value=1e12))
def test_triangular_output_clamps_outside_the_universe(lo, width, n, far):
    """Far outside [lo, hi] the triangular output is the edge rule's consequent, not 0."""
    hi = lo + width
    assume(hi > lo)
    c = centres(lo, hi, n)
    below, above = lo - far * width, hi + far * width
    t = tol(lo, hi)
    assert abs(infer_shift(below, lo, hi, n, +1) - c[1]) <= t       # U_1 -> U_2
    assert abs(infer_shift(below, lo, hi, n, -1) - c[0]) <= t       # U_1 -> U_1 (edge)
    assert abs(infer_shift(above, lo, hi, n, -1) - c[n - 2]) <= t   # U_n -> U_{n-1}
    assert abs(infer_shift(above, lo, hi, n, +1) - c[n - 1]) <= t   # U_n -> U_n (edge)


@pytest.mark.parametrize("u", [-1e300, -1e9, 1e9, 1e300])
@pytest.mark.parametrize("direction", [1, -1])
def test_gaussian_output_outside_the_universe_is_the_edge_value(u, direction):
    """Gaussian inference far outside the universe is finite and equals the value at the edge
    centre (no ZeroDivisionError from all-zero degrees, no silent 0)."""
    lo, hi, n = 2.0, 9.0, 7
    c = centres(lo, hi, n)
    edge = c[0] if u < lo else c[-1]
    out = infer_shift(u, lo, hi, n, direction, "gaussian")
    assert math.isfinite(out)
    assert out == pytest.approx(infer_shift(edge, lo, hi, n, direction, "gaussian"), abs=1e-12)
    assert lo < out < hi


def test_clamp_example_far_below_with_increase_gives_c2():
    """u = -1e6 far below [0, 10] (n = 5) with increase gives c_2 = 3.0."""
    assert infer_shift(-1e6, 0.0, 10.0, 5, +1) == pytest.approx(3.0, abs=1e-12)


@pytest.mark.parametrize("degrees", [(0.0, 0.0, 0.0), (), (0.0,)])
def test_defuzzify_without_firing_rule_raises(degrees):
    """defuzzify with all-zero (or no) degrees raises ValueError instead of returning 0."""
    with pytest.raises(ValueError):
        defuzzify(degrees, (1.0, 2.0, 3.0)[: len(degrees)])


def test_defuzzify_is_the_weighted_average():
    """defuzzify is sum(mu * y) / sum(mu): (1*2 + 3*6) / 4 = 5."""
    assert defuzzify((1.0, 3.0), (2.0, 6.0)) == pytest.approx(5.0, abs=1e-15)


@pytest.mark.parametrize("n", [1, 0, -3])
def test_partition_rejects_fewer_than_two_subsets(n):
    """Partition(n < 2) raises ValueError."""
    with pytest.raises(ValueError):
        Partition(0.0, 1.0, n)


@pytest.mark.parametrize("lo,hi", [(1.0, 1.0), (2.0, 1.0), (0.0, math.inf), (math.nan, 1.0)])
def test_partition_rejects_empty_or_non_finite_universe(lo, hi):
    """Partition with lo >= hi (or a non-finite bound) raises ValueError."""
    with pytest.raises(ValueError):
        Partition(lo, hi, 7)


@given(lo=LO, width=WIDTH, n=N)
def test_partition_centres_are_segment_midpoints(lo, width, n):
    """Partition centres are lo + (i + 1/2) delta, with delta = (hi - lo) / n."""
    hi = lo + width
    assume(hi > lo)
    p = Partition(lo, hi, n)
    assert p.delta == pytest.approx((hi - lo) / n, rel=1e-12)
    for got, want in zip(p.centres, centres(lo, hi, n), strict=True):
        assert abs(got - want) <= tol(lo, hi)


@given(lo=st.floats(-1e3, 1e3), width=st.floats(0.1, 1e3), n=st.integers(2, 15),
       t=st.floats(0.0, 1.0))
def test_partition_degrees_are_the_triangular_membership_functions(lo, width, n, t):
    """Inside the centres, each partition degree equals the triangular membership function
    of that subset (centre c_i, feet at c_i -/+ delta)."""
    from rcsmflc.control.fuzzy import triangular

    p = Partition(lo, lo + width, n)
    c, d = p.centres, p.delta
    x = c[0] + t * (c[-1] - c[0])
    for mu, ci in zip(p.degrees(x), c):
        assert mu == pytest.approx(triangular(x, ci - d, ci, ci + d), abs=1e-9)
