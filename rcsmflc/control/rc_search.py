"""The robust RC-SMFLC's bracket search: how wide the next step of u is.

The paper narrows at every crossing (eq. 44) and never widens again, so after a change of
the plant u* can lie outside the bracket and the shrunken delta takes minutes to reach it
(SPEC §1.2).  Between crossings this part sets delta instead: an exponential search while
sigma does not shrink, a secant landing while it does, a wait while the plant has not yet
answered the last crossing, and a floor.  Parameters ``expand_factor``, ``landing``,
``bracket_margin`` (applied by the law's narrowing), ``lag_refractory`` and
``min_delta_frac``.
"""

from __future__ import annotations

import math

from .rc_params import RCParams

#: an error beyond this many times the last excursion's peak (or the noise threshold, if
#: larger) is a new disturbance: the law stops waiting out the lag of the last crossing and
#: widens its search
NEW_EXCURSION_RATIO = 2.0


class BracketSearch:
    """Has sigma crossed 0 (narrow to the bracket), and if not, how wide is the next subset?

    It keeps the side of sigma, its last value, the excursions between crossings (their
    peaks of |ebar|, for the new-disturbance rule here and the limit-cycle test of
    :class:`~rcsmflc.control.rc_timing.PlantTiming`), the events since the last crossing and
    the last step (``moved``, set by the law: the secant's run).

    Parameters
    ----------
    p : RCParams
        The law's parameters (``n_subsets``, ``expand_factor``, ``landing``,
        ``lag_refractory``, ``noise_sigmas``, ``min_delta_frac``).
    u_range : float
        The actuator's range ``u_max - u_min``.
    """

    def __init__(self, p: RCParams, u_range: float) -> None:
        self.p = p
        self.u_range = u_range
        #: the narrowest universe (n subsets of the floor of delta)
        self.min_width = p.n_subsets * p.min_delta_frac * u_range
        # the bounds of delta: the floor (the narrowest universe's subset) and range / n
        self.delta_floor = self.min_width / p.n_subsets
        self.delta_ceil = u_range / p.n_subsets
        self.side = 0
        self.sigma_prev = math.nan
        self.moved = 0.0  # the last event's step of u (0 where it held)
        self.since = 0  # events since the last crossing
        self.lag_open = False  # the lag of the last crossing not yet measured
        self.crossed = False  # this event's sigma changed side
        self.answered = False  # this event's sigma turned back after the last crossing
        self.expansions = 0
        self.peak = self.peak_last = self.peak_before = self.peak_same = 0.0

    def step(self, sigma: float, side: int, ebar: float, sem: float, delta: float,
             moving: bool, lag_events: float) -> float | None:
        """This event's search, sigma on ``side`` (+-1) with the mean error ``ebar`` (standard
        error ``sem``), the universe's present ``delta`` and the refractory ``lag_events``.

        Returns
        -------
        float or None
            The next delta, within the floor and the range / n, where sigma kept its side;
            ``None`` on the first side seen and where sigma changed side (``crossed``: the
            excursion ended, the law narrows to the bracket, eq. 44).  ``answered`` is set
            where sigma turned back toward 0 for the first time after a crossing: the events
            ``since`` it are the plant's lag, for the law to measure.
        """
        # min()/max() written as conditional expressions (the same values, NaN and ties
        # included: max(a, b) is ``b if b > a else a``): each builtin costs ~0.25 us on
        # CPython 3.11, as much as the rest of a line, and this runs at every event
        self.since += 1
        ebar_abs = abs(ebar)
        if ebar_abs > self.peak:
            self.peak = ebar_abs
        last_side, self.side = self.side, side
        sigma_prev, self.sigma_prev = self.sigma_prev, sigma
        self.crossed = self.answered = False
        if not last_side:
            return None
        if side != last_side:
            # the excursion just ended, and the last one on the same side (two crossings ago)
            self.peak_same, self.peak_before = self.peak_before, self.peak_last
            self.peak_last, self.peak = self.peak, 0.0
            self.since = 0
            self.lag_open = self.crossed = True
            return None
        p = self.p
        progress = abs(sigma_prev) - abs(sigma)
        if progress > 0:
            if self.lag_open:
                self.lag_open = False
                self.answered = True
            if self.moved > 0:
                # secant on sigma(u): a fraction of the step that would land sigma on 0,
                # within a factor expand_factor of the present delta
                d = p.landing * abs(sigma) * self.moved / progress
                d_lo, d_hi = delta / p.expand_factor, delta * p.expand_factor
                d = d_lo if d_lo > d else d
                d = d_hi if d_hi < d else d
            else:
                d = self._widen(delta)
        elif progress <= 0 and p.lag_refractory and not moving and self.since <= lag_events \
                and not self._outgrown(ebar_abs, sem):
            # the plant has not answered the crossing yet: wait
            d = delta
        else:
            d = self._widen(delta)
        d = self.delta_floor if self.delta_floor > d else d
        return self.delta_ceil if self.delta_ceil < d else d

    def _widen(self, delta: float) -> float:
        """No progress: the search widens by ``expand_factor``."""
        self.expansions += 1
        return delta * self.p.expand_factor

    def _outgrown(self, ebar_abs: float, sem: float) -> bool:
        """Whether the error ``|ebar|`` has outgrown the last excursion (its peak, or the noise
        threshold if larger): a new disturbance, not the old one's lag."""
        noise, peak_last = self.p.noise_sigmas * sem, self.peak_last
        return ebar_abs > NEW_EXCURSION_RATIO * (noise if noise > peak_last else peak_last)
