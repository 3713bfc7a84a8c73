"""Fuzzy inference: membership functions, partitions and the shift rule base of RC-SMFLC.

Everything here is the real inference of eq. (45): a singleton fuzzifier, product inference
and the centre-of-gravity (weighted-average) defuzzifier

    f(x) = sum_l y_l * prod_i mu_l(x_i) / sum_l prod_i mu_l(x_i)

The functions are written on plain floats and tuples because one RC-SMFLC update must cost
a few microseconds of Python (see ``tools/bench_controllers.py``); numpy dispatch on arrays
of seven elements would cost more than the arithmetic.

Outside the universe the partition clamps: the outermost subsets are shoulders (membership
1 beyond their centre), so the degrees never all vanish and the defuzzifier never divides by
zero nor silently returns 0.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

Shape = Literal["triangular", "gaussian"]
SHAPES = ("triangular", "gaussian")
#: most subsets a controller's partition may have: the paper uses 7, fuzzy controllers rarely
#: more than 15; the diagonal FLC's rule table is n x n (1e4 entries at 100, GBs at 1e7)
MAX_SUBSETS = 100


def triangular(x: float, left: float, centre: float, right: float) -> float:
    """Triangular membership degree of ``x`` (1 at ``centre``, 0 at ``left``/``right``).

    The reference definition; :func:`membership_degrees` computes the same two degrees
    from x's position in its cell, which sums to exactly 1 where this form would lose
    digits (a narrow universe far from zero).
    """
    if x <= left or x >= right:
        return 1.0 if x == centre else 0.0
    if x <= centre:
        return (x - left) / (centre - left)
    return (right - x) / (right - centre)


def gaussian(x: float, centre: float, sigma: float) -> float:
    """Gaussian membership degree ``exp(-((x - c)/sigma)^2)`` as in eq. (45)."""
    z = (x - centre) / sigma
    return math.exp(-z * z)


@dataclass(frozen=True)
class Partition:
    """A partition of the universe ``[lo, hi]`` into ``n`` equal fuzzy subsets U_1..U_n.

    The universe is divided into ``n`` equal segments of width ``delta = (hi - lo) / n``
    (Section 4.3: "division of the interval ... in n equal segments"); subset U_i is centred
    on the middle of segment i, so adjacent centres are ``delta`` apart.

    Parameters
    ----------
    lo, hi : float
        Universe bounds (``lo < hi``), in the controller's output units.
    n : int
        Number of subsets, ``n >= 2``.
    shape : {"triangular", "gaussian"}
        Triangular subsets of half-width ``delta`` form a partition of unity between the
        centres; Gaussian subsets use ``sigma = delta * sigma_factor``.
    sigma_factor : float
        Gaussian width relative to the centre spacing.
    """

    lo: float
    hi: float
    n: int
    shape: Shape = "triangular"
    sigma_factor: float = 0.6

    def __post_init__(self) -> None:
        if self.n < 2:
            raise ValueError(f"n_subsets must be >= 2, got {self.n}")
        if not (math.isfinite(self.lo) and math.isfinite(self.hi)) or self.lo >= self.hi:
            raise ValueError(f"universe must satisfy lo < hi (finite), got [{self.lo}, {self.hi}]")
        if self.shape not in SHAPES:
            raise ValueError(f"shape must be one of {', '.join(SHAPES)}, got {self.shape!r}")

    @property
    def delta(self) -> float:
        """Spacing of adjacent centres, ``(hi - lo) / n``."""
        return (self.hi - self.lo) / self.n

    @property
    def centres(self) -> tuple[float, ...]:
        """Centres u_1..u_n of the subsets."""
        d = self.delta
        return tuple(self.lo + (i + 0.5) * d for i in range(self.n))

    def degrees(self, x: float) -> tuple[float, ...]:
        """Membership degrees mu_i(x) of a crisp value (singleton fuzzifier)."""
        return membership_degrees(x, self.lo, self.delta, self.n, self.shape, self.sigma_factor)


def membership_degrees(
    x: float, lo: float, delta: float, n: int, shape: str = "triangular", sigma_factor: float = 0.6
) -> tuple[float, ...]:
    """Degrees of ``x`` in ``n`` subsets centred at ``lo + (i + 1/2) delta``.

    The first and last subsets are shoulders: beyond their centres the degree stays 1, so
    a value outside the universe fires the outermost rule instead of none.
    """
    if x != x:
        raise ValueError("fuzzy input is NaN")
    c0 = lo + 0.5 * delta
    cn = c0 + (n - 1) * delta
    if x <= c0:
        x = c0
    elif x >= cn:
        x = cn
    if shape == "triangular":
        # Only the two subsets around x fire; position within the cell gives both degrees.
        pos = (x - c0) / delta
        i = min(int(pos), n - 2)
        w = min(max(pos - i, 0.0), 1.0)  # rounding at the last centre must not leave [0, 1]
        mu = [0.0] * n
        mu[i] = 1.0 - w
        mu[i + 1] = w
        return tuple(mu)
    sigma = delta * sigma_factor
    return tuple(gaussian(x, c0 + i * delta, sigma) for i in range(n))


def defuzzify(degrees: Sequence[float], outputs: Sequence[float]) -> float:
    """Centre-of-gravity / weighted average of singleton outputs, eq. (45).

    Raises
    ------
    ValueError
        If no rule fires (all degrees zero), rather than returning a silent 0.
    """
    num = 0.0
    den = 0.0
    for mu, y in zip(degrees, outputs):
        num += mu * y
        den += mu
    if den <= 0.0:
        raise ValueError("no fuzzy rule fired: all membership degrees are zero")
    return num / den


def shift_rule_outputs(centres: Sequence[float], direction: int) -> tuple[float, ...]:
    """Consequents of the RC-SMFLC rule base for one direction (Section 4.2).

    ``direction = +1`` (increase): ``IF u_k is U_i THEN u_{k+1} is U_{i+1}``;
    ``direction = -1`` (decrease): ``IF u_k is U_i THEN u_{k+1} is U_{i-1}``.
    The top (bottom) subset maps onto itself: the universe's edge cannot be passed.
    """
    n = len(centres)
    if direction > 0:
        return tuple(centres[min(i + 1, n - 1)] for i in range(n))
    return tuple(centres[max(i - 1, 0)] for i in range(n))


def infer_shift(
    u: float,
    lo: float,
    hi: float,
    n: int,
    direction: int,
    shape: str = "triangular",
    sigma_factor: float = 0.6,
) -> float:
    """One inference of the increase/decrease rule base over ``n`` subsets of ``[lo, hi]``.

    Fuzzifies ``u`` (singleton), fires the rules ``U_i -> U_{i +/- 1}`` (``direction`` +1 or
    -1) with product inference and defuzzifies by centre of gravity (eq. 45).  With
    triangular subsets this equals ``u + direction * delta`` between operating points
    (Fig. 17); with Gaussians it is a smooth, monotone interpolation of the same operating
    points.
    """
    delta = (hi - lo) / n
    c0 = lo + 0.5 * delta
    if shape == "triangular":
        # The triangular path, unrolled: identical arithmetic to membership_degrees +
        # defuzzify over the two firing rules, without building tuples (hot path).
        m = n - 1
        cn = c0 + m * delta
        x = c0 if u <= c0 else (cn if u >= cn else u)
        pos = (x - c0) / delta
        # Clamps as conditional expressions, not min()/max(): same values, but each builtin
        # call costs ~0.2 us on CPython, which was most of this function's time.
        i = int(pos)
        if i >= m:
            i = m - 1
        w = pos - i
        w = 1.0 if w > 1.0 else w  # rounding at the last centre
        # the rules of the two firing subsets U_i, U_{i+1}: their consequents one subset
        # up (down), the edge's own subset at the edge (0 <= i <= m - 1, so only one
        # clamp can bind in each direction)
        if direction > 0:
            j_lo, j_hi = i + 1, (m if i + 2 > m else i + 2)
        else:
            j_lo, j_hi = (0 if i < 1 else i - 1), i
        return (1.0 - w) * (c0 + j_lo * delta) + w * (c0 + j_hi * delta)
    centres = tuple(c0 + i * delta for i in range(n))
    mu = membership_degrees(u, lo, delta, n, shape, sigma_factor)
    return defuzzify(mu, shift_rule_outputs(centres, direction))


def triangular_degrees(x: float, centres: Sequence[float]) -> tuple[float, ...]:
    """Degrees of ``x`` in triangular subsets peaked at increasing, not necessarily equally
    spaced, ``centres``; each reaches 0 at its neighbours' centres.

    The subsets form a partition of unity (at most two fire), so where the centres are
    equally spaced the degrees are those of :func:`membership_degrees`; the outermost
    subsets are shoulders as there.  Unequal spacing is how Section 3.8.2 shapes a
    nonlinear transfer characteristic (the position of the operating points).
    """
    if x != x:
        raise ValueError("fuzzy input is NaN")
    n = len(centres)
    mu = [0.0] * n
    if x <= centres[0]:
        mu[0] = 1.0
        return tuple(mu)
    if x >= centres[-1]:
        mu[-1] = 1.0
        return tuple(mu)
    i = bisect.bisect_right(centres, x) - 1
    w = (x - centres[i]) / (centres[i + 1] - centres[i])
    w = 1.0 if w > 1.0 else w  # rounding near the upper centre must not leave [0, 1]
    mu[i] = 1.0 - w
    mu[i + 1] = w
    return tuple(mu)


def infer_table(
    x: float, centres: Sequence[float], outputs: Sequence[float], shape: str = "triangular",
    sigma_factor: float = 0.6,
) -> float:
    """Single-input fuzzy map: rules ``IF x is X_i THEN y = outputs[i]``, eq. (45).

    Used by SMFLC (input s).  ``centres`` must be increasing; triangular subsets may be
    unequally spaced (:func:`triangular_degrees`), Gaussian ones must be equally spaced
    (their width is ``sigma_factor`` times the spacing).
    """
    if shape == "triangular":
        return defuzzify(triangular_degrees(x, centres), outputs)
    n = len(centres)
    delta = (centres[-1] - centres[0]) / (n - 1)
    lo = centres[0] - 0.5 * delta
    return defuzzify(membership_degrees(x, lo, delta, n, shape, sigma_factor), outputs)


def infer_grid(mu_a: Sequence[float], mu_b: Sequence[float],
               table: Sequence[Sequence[float]]) -> float:
    """Two-input rule base ``IF a is A_i AND b is B_j THEN y = table[i][j]``, eq. (45).

    ``mu_a``, ``mu_b`` are the inputs' membership degrees (singleton fuzzifier); the rule's
    degree is their product (product inference) and the output the centre of gravity of
    the singleton consequents.  Used by the diagonal FLC and the extracted rule base (inputs
    e and edot).  Only the rules that fire are visited: with triangular subsets four.

    Raises
    ------
    ValueError
        If no rule fires (all degrees zero).
    """
    num = den = 0.0
    for i, a in enumerate(mu_a):
        if a:
            row = table[i]
            for j, b in enumerate(mu_b):
                if b:
                    w = a * b
                    num += w * row[j]
                    den += w
    if den <= 0.0:
        raise ValueError("no fuzzy rule fired: all membership degrees are zero")
    return num / den
