"""The paper's RC-SMFLC core (Section 4, eqs. 41-46), shared by the faithful and the robust law.

Held against Section 4:

* the sliding condition ``s = e * edot`` (eq. 43), ``e = y - y_d``;
* rules R1-R4 (Section 4.2), :func:`next_mode`: converging (``s < 0``) keeps the direction
  of change of u, diverging (``s > 0``) reverses it;
* the rule base ``IF u_k is U_i THEN u_{k+1} is U_{i+1}`` (increase) or ``... U_{i-1}``
  (decrease) over ``n`` equal subsets of the universe ``[universe_lo, universe_hi]``,
  inferred with eq. (45) (:meth:`RCCore._shift`, by :func:`~rcsmflc.control.fuzzy.infer_shift`);
* narrowing (Fig. 18, eq. 44), :meth:`RCCore._narrow`: at a crossing the universe becomes
  the bracket between the last control values either side, divided again into ``n``
  subsets, so ``delta = width / n`` shrinks as the output nears the set-point;
* eq. (46): no model (``b_hat = 1, f_hat = 0, G = 1``), start from ``u0``
  (:meth:`RCCore._initial_universe` places the first universe around it).

What one law does with these (every sample, or once per event on a predicted error) is the
law's own: :mod:`rcsmflc.control.rc_faithful`, :mod:`rcsmflc.control.rc_smflc`.
"""

from __future__ import annotations

from .base import Controller
from .fuzzy import infer_shift


def next_mode(mode: int, s_sign: int) -> int:
    """Rules R1-R4 of Section 4.2.

    Parameters
    ----------
    mode : {+1, -1}
        Previous control action: +1 increase, -1 decrease.
    s_sign : {-1, 0, +1}
        ``sign(e * edot)``.

    Returns
    -------
    int
        R1/R2: ``s < 0`` (converging) keeps ``mode``; R3/R4: ``s > 0`` (diverging) reverses
        it.  ``s = 0`` carries no information and keeps the mode.
    """
    return -mode if s_sign > 0 else mode


class RCCore(Controller):
    """The universe of the control and its n subsets, the bracket narrowing (eq. 44) and
    one inference of the rule base (eq. 45); ``self.p`` is an :class:`RCParams`."""

    def _initial_universe(self, default_width: float) -> tuple[float, float]:
        """The first universe: ``universe_lo/hi`` if given, else ``default_width`` around u."""
        p = self.p
        if p.universe_lo is not None and p.universe_hi is not None:
            lo, hi = p.universe_lo, p.universe_hi
        else:
            lo, hi = self.u - 0.5 * default_width, self.u + 0.5 * default_width
        return self._fit(lo, hi)

    def _fit(self, lo: float, hi: float) -> tuple[float, float]:
        """Shift/clip ``[lo, hi]`` into the actuator limits, keeping a non-zero width."""
        # min() written out (the same value; a builtin call costs ~0.25 us on CPython 3.11,
        # and this runs at most events of the robust law)
        width, u_range = hi - lo, self.u_max - self.u_min
        if u_range < width:
            width = u_range
        if lo < self.u_min:
            lo, hi = self.u_min, self.u_min + width
        if hi > self.u_max:
            lo, hi = self.u_max - width, self.u_max
        return lo, hi

    def _set_universe(self, lo: float, hi: float) -> None:
        """The universe ``[lo, hi]`` in ``n`` equal subsets: ``delta = width / n``."""
        self.universe_lo, self.universe_hi = lo, hi
        self.delta = (hi - lo) / self.p.n_subsets

    def _narrow(self, u_a: float, u_b: float, margin: float, min_width: float) -> None:
        """Eq. (44)/Fig. 18: the universe becomes the bracket between the two last values
        (widened by ``margin`` of its width on each side, at least ``min_width`` wide)."""
        lo, hi = (u_a, u_b) if u_a <= u_b else (u_b, u_a)
        width = (hi - lo) * (1.0 + 2.0 * margin)
        if min_width > width:  # max(), written out as in _fit
            width = min_width
        mid = 0.5 * (lo + hi)
        self._set_universe(*self._fit(mid - 0.5 * width, mid + 0.5 * width))
        self.crossings += 1

    def _shift(self, mode: int) -> float:
        """One inference of the increase/decrease rule base (eq. 45); counts the event.

        The operating points are the n segments' centres, or (``operating_points =
        "nodes"``) the n + 1 ends of the segments: n + 1 subsets one ``delta`` apart from
        ``universe_lo`` to ``universe_hi``, whose segments reach half a step beyond."""
        self.events += 1
        p = self.p
        lo, hi, n = self.universe_lo, self.universe_hi, p.n_subsets
        if p.operating_points == "nodes":
            half = 0.5 * (hi - lo) / n
            lo, hi, n = lo - half, hi + half, n + 1
        return infer_shift(self.u, lo, hi, n, mode, p.shape, p.sigma_factor)
