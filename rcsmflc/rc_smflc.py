"""The RC-SMFLC law of Section 4 (eqs. 41-46): paper-faithful and robust.

Both variants share the paper's structure:

* the sliding condition ``s = e * edot`` (eq. 43) with ``e = y - y_d``;
* rules R1-R4 (Section 4.2): converging (``s < 0``) keeps the direction of change of u,
  diverging (``s > 0``) reverses it (increase <-> decrease), see :func:`next_mode`;
* the change is realised by the fuzzy rule base ``IF u_k is U_i THEN u_{k+1} is U_{i+1}``
  (increase) or ``... U_{i-1}`` (decrease) over ``n`` subsets of the control universe,
  inferred with eq. (45) (:func:`rcsmflc.fuzzy.infer_shift`);
* narrowing (Fig. 18, eq. 44): at a crossing of the diagonal ``e = 0`` the universe becomes
  the interval between the last control value on either side of ``e = 0``, divided again
  into ``n`` subsets, so ``delta = width / n`` shrinks as the output nears the set-point;
* eq. (46): no model (``b_hat = 1, f_hat = 0, G = 1``), start from ``u0``.

``rcsmflc-faithful`` applies this at every sample, exactly as stated.  SPEC §1.2 lists how
that fails on real dynamics; ``rcsmflc`` (the default) keeps the same rules and adds, each
as a named parameter of :class:`RCParams`:

``event_period_s``
    time-scale separation: the law acts once per event period on the *mean* error of the
    period, so a lagging plant has time to answer a change of u and noise averages out;
``edot_filter_s``
    an optional first-order filter on the event-to-event error rate;
``noise_sigmas``
    a change of the mean error counts as a sign of ``edot`` only when it exceeds this many
    standard errors of the mean (measured within the period), so noise cannot flip modes;
``refractory_events``
    after a reversal no further reversal for this many events (a lagging plant keeps
    diverging for a while after a correct reversal);
``expand_after_events`` / ``expand_factor``
    re-expansion: when the error keeps its sign and does not shrink by ``progress_ratio``
    for this many events, the window decides: if the error grew measurably over it the
    direction is wrong (R3/R4 judged over the window, where noise no longer hides it), else
    the bracket no longer holds u* (the plant changed): delta grows by ``expand_factor``
    and the universe is re-centred ahead of u;
``bracket_margin``
    the narrowed bracket is widened by this fraction of its width on each side, because
    with plant lag the values at a crossing straddle u* only approximately;
``track_setpoint``
    on a moving set-point (``yd_rate != 0``) u moves the way the set-point moves and the
    law adapts its rate: behind the set-point delta grows, ahead of it delta shrinks;
    reversing on ``e * edot > 0`` there would be wrong (SPEC §1.2);
``track_lead_events``
    the tracking rule judges the error this many events ahead (``e + T edot``), because
    acting on the present error makes the rate overshoot by the plant lag;
``anti_windup``
    while the actuator is saturated in the current direction, u is held, not pushed on.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from .config import require, show
from .controller import Controller, register
from .fuzzy import MAX_SUBSETS, infer_shift


#: longest event period of the robust law, s
MAX_EVENT_PERIOD_S = 3600.0
#: widest bracket margin (fraction of the bracket's width added on each side)
MAX_BRACKET_MARGIN = 10.0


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


@dataclass
class RCParams:
    """Parameters of both RC-SMFLC variants (the faithful law ignores the robust ones).

    Attributes
    ----------
    n_subsets : int
        Number n of fuzzy subsets of the control universe (>= 2).
    shape : {"triangular", "gaussian"}
        Membership function shape.
    sigma_factor : float
        Gaussian width relative to the subset spacing.
    u0 : float or None
        Initial control value (eq. 46), clipped to the actuator limits; ``None`` (default):
        the input that holds the plant at rest where it starts (the controller's
        ``u_initial``, a bumpless start; 0 on the rover, whose feedforward carries the rest).
    initial_mode : {1, -1}
        First control action: increase (+1) or decrease (-1).
    universe_lo, universe_hi : float or None
        Initial universe; ``None`` = the actuator limits (faithful law) or a window of
        ``initial_width_frac`` of the actuator range around the initial output (robust law).
    event_period_s, edot_filter_s, noise_sigmas, refractory_events, expand_after_events,
    expand_factor, progress_ratio, bracket_margin, anti_windup, track_setpoint,
    track_lead_events, initial_width_frac,
    min_delta_frac :
        The robust law's remedies (see the module docstring).  ``min_delta_frac`` is the
        floor of delta as a fraction of the actuator range, so the law never freezes.
    """

    n_subsets: int = 7
    shape: Literal["triangular", "gaussian"] = "triangular"
    sigma_factor: float = 0.6
    u0: float | None = None
    initial_mode: Literal[1, -1] = 1
    universe_lo: float | None = None
    universe_hi: float | None = None
    event_period_s: float = 0.25
    edot_filter_s: float = 0.0
    noise_sigmas: float = 3.0
    refractory_events: int = 2
    expand_after_events: int = 3
    expand_factor: float = 2.0
    progress_ratio: float = 0.9
    bracket_margin: float = 0.5
    anti_windup: bool = True
    track_setpoint: bool = True
    track_lead_events: float = 3.0
    lead_events: float = 3.0
    overshoot_ratio: float = 0.1
    initial_error_frac: float = 0.1
    interpolate: bool = True
    initial_width_frac: float = 0.1
    min_delta_frac: float = 1e-4

    def validate(self) -> None:
        require(2 <= self.n_subsets <= MAX_SUBSETS, "n_subsets",
                f"must be in [2, {MAX_SUBSETS}], got {show(self.n_subsets)}")
        require(self.sigma_factor > 0, "sigma_factor", "must be > 0")
        if self.universe_lo is not None and self.universe_hi is not None:
            require(self.universe_lo < self.universe_hi, "universe_lo",
                    f"must be < universe_hi, got {self.universe_lo} >= {self.universe_hi}")
        # an hour: the shipped 0.25 s x 14400; 1e308 overflowed counting samples per period
        require(0 < self.event_period_s <= MAX_EVENT_PERIOD_S, "event_period_s",
                f"must be in (0, {MAX_EVENT_PERIOD_S:g}] s, got {show(self.event_period_s)}")
        require(self.edot_filter_s >= 0, "edot_filter_s", "must be >= 0")
        require(self.noise_sigmas >= 0, "noise_sigmas", "must be >= 0")
        require(self.refractory_events >= 0, "refractory_events", "must be >= 0")
        require(self.expand_after_events >= 1, "expand_after_events", "must be >= 1")
        require(self.expand_factor >= 1, "expand_factor", "must be >= 1")
        require(0 < self.progress_ratio <= 1, "progress_ratio", "must be in (0, 1]")
        # 0.5 shipped; 1e308 made the narrowed universe inf - inf = NaN wide
        require(0 <= self.bracket_margin <= MAX_BRACKET_MARGIN, "bracket_margin",
                f"must be in [0, {MAX_BRACKET_MARGIN:g}], got {show(self.bracket_margin)}")
        require(self.track_lead_events >= 0, "track_lead_events", "must be >= 0")
        require(0 < self.lead_events <= 1000, "lead_events", "must be in (0, 1000]")
        require(0 < self.overshoot_ratio <= 10, "overshoot_ratio", "must be in (0, 10]")
        require(0 < self.initial_error_frac <= 1, "initial_error_frac", "must be in (0, 1]")
        require(0 < self.initial_width_frac <= 1, "initial_width_frac", "must be in (0, 1]")
        require(0 < self.min_delta_frac < 1, "min_delta_frac", "must be in (0, 1)")


class _RCBase(Controller):
    Params = RCParams

    def _initial_universe(self, default_width: float) -> tuple[float, float]:
        p = self.p
        if p.universe_lo is not None and p.universe_hi is not None:
            lo, hi = p.universe_lo, p.universe_hi
        else:
            lo, hi = self.u - 0.5 * default_width, self.u + 0.5 * default_width
        return self._fit(lo, hi)

    def _fit(self, lo: float, hi: float) -> tuple[float, float]:
        """Shift/clip ``[lo, hi]`` into the actuator limits, keeping a non-zero width."""
        width = min(hi - lo, self.u_max - self.u_min)
        if lo < self.u_min:
            lo, hi = self.u_min, self.u_min + width
        if hi > self.u_max:
            lo, hi = self.u_max - width, self.u_max
        return lo, hi

    def _set_universe(self, lo: float, hi: float) -> None:
        self.universe_lo, self.universe_hi = lo, hi
        self.delta = (hi - lo) / self.p.n_subsets

    def _narrow(self, u_a: float, u_b: float, margin: float, min_width: float) -> None:
        """Eq. (44)/Fig. 18: the universe becomes the bracket between the two last values."""
        lo, hi = (u_a, u_b) if u_a <= u_b else (u_b, u_a)
        width = max((hi - lo) * (1.0 + 2.0 * margin), min_width)
        mid = 0.5 * (lo + hi)
        self._set_universe(*self._fit(mid - 0.5 * width, mid + 0.5 * width))
        self.crossings += 1

    def _shift(self, mode: int) -> float:
        """One inference of the increase/decrease rule base (eq. 45)."""
        self.events += 1
        return infer_shift(self.u, self.universe_lo, self.universe_hi, self.p.n_subsets,
                           mode, self.p.shape, self.p.sigma_factor)


@register
class FaithfulRCSMFLC(_RCBase):
    """RC-SMFLC exactly as Section 4 states it: one event per sample.

    ``edot`` is the backward difference of e over one sample; at every sample R1-R4 choose
    the direction and the rule base moves u by one subset; at every crossing of ``e = 0``
    the universe narrows to ``[u_{k-1}, u_k]`` (the last inputs in effect on either side).
    The universe starts as the actuator range (or ``universe_lo/hi``).
    """

    name = "rcsmflc-faithful"

    def reset(self) -> None:
        self._reset_common(self.p.u0)
        self.mode = self.p.initial_mode
        self._set_universe(*self._initial_universe(self.u_max - self.u_min))
        self._e_prev = math.nan
        self._u_side = {1: self.u, -1: self.u}
        # A degenerate bracket (equal values) would make delta 0; keep a tiny floor.
        self._min_width = 1e-9 * (self.u_max - self.u_min)

    def _update(self, y: float, y_d: float, yd_rate: float, saturation: int) -> float:
        e = y - y_d
        e_prev = self._e_prev
        self._e_prev = e
        side = 1 if e > 0 else (-1 if e < 0 else 0)
        if e_prev != e_prev:  # first sample: no edot yet, act in the initial direction
            if side:
                self._u_side[side] = self.u
            return self._shift(self.mode)
        if e * e_prev < 0:  # sign(e_k e_{k+1}) < 0: crossing of the diagonal e = 0
            self._narrow(self._u_side[-side], self.u, 0.0, self._min_width)
        if side:
            self._u_side[side] = self.u
        edot = (e - e_prev) / self.dt_s
        s = e * edot
        self.mode = next_mode(self.mode, (s > 0) - (s < 0))
        return self._shift(self.mode)


@register
class RCSMFLC(_RCBase):
    """The robust RC-SMFLC (default): the paper's rules on an event time scale.

    See the module docstring for each remedy.  Between events u is held.  An event uses the
    mean error over its period; the change of that mean between events is the (filtered)
    ``edot``.  Crossings, narrowing and R1-R4 are the paper's; re-expansion, refractory
    reversals, the noise test and anti-windup are the additions.
    """

    name = "rcsmflc"

    def reset(self) -> None:
        p = self.p
        self._reset_common(p.u0)
        self.mode = p.initial_mode
        span = self.u_max - self.u_min
        self._set_universe(*self._initial_universe(p.initial_width_frac * span))
        self._min_width = p.n_subsets * p.min_delta_frac * span
        self._m = max(1, round(p.event_period_s / self.dt_s))
        #: samples per event period (the law acts once per period, on its mean error)
        self.samples_per_event = self._m
        self._alpha = 1.0 if p.edot_filter_s == 0 else 1.0 - math.exp(
            -self._m * self.dt_s / p.edot_filter_s)
        self._sum = self._sq = self._rsum = 0.0
        self._left = self._m  # samples until the next event
        self._ebar_prev = math.nan
        self._sem_prev = 0.0
        self._rate = 0.0
        self._refractory = 0
        self._stall = 0
        self._stall_ref = 0.0
        self.expansions = 0
        self._u_side = {1: self.u, -1: self.u}

    def update(self, y: float, y_d: float, yd_rate: float = 0.0, saturation: int = 0) -> float:
        """Per sample: add the error to the event period's sums; act at the period's end.

        The base class's update, with the samples between events kept to a few additions.
        """
        e = y - y_d
        if (e - e) + (yd_rate - yd_rate) != 0.0:  # NaN if any input is NaN or inf
            return self._hold()
        self._sum += e
        self._sq += e * e
        if yd_rate:
            self._rsum += yd_rate
        self._left -= 1
        if self._left:
            return self.u
        sums = self._sum, self._sq, self._m, saturation, self._rsum
        self._sum = self._sq = self._rsum = 0.0
        self._left = self._m
        return self.update_window(*sums)

    def update_window(self, sum_e: float, sum_e2: float, n: int, saturation: int = 0,
                      sum_rate: float = 0.0) -> float:
        """One event from the sums over its period of ``n`` samples: of the error, of its
        square and of the set-point rate.  Returns the new output (held until the next).

        For a caller that runs this law on its event time scale itself
        (:class:`rcsmflc.hybrid.Hybrid`, whose PD acts every physics step); ``n`` is
        ``samples_per_event``.  :meth:`update` ends every period with this call.
        """
        ebar = sum_e / n
        sem = math.sqrt(max(sum_e2 / n - ebar * ebar, 0.0) / n)
        return self._limit(self._event(ebar, sem, sum_rate / n, saturation))

    def _event(self, ebar: float, sem: float, rate_d: float, saturation: int) -> float:
        """One event: R1-R4 on the period's mean error ``ebar`` (standard error ``sem``),
        narrowing, re-expansion, set-point tracking."""
        p = self.p
        ebar_prev = self._ebar_prev
        self._ebar_prev = ebar
        side = 1 if ebar > 0 else (-1 if ebar < 0 else 0)
        if ebar_prev != ebar_prev:  # first event
            self._sem_prev = sem
            if side:
                self._u_side[side] = self.u
            return self._step(saturation)

        crossed = ebar * ebar_prev < 0
        tracking = p.track_setpoint and rate_d != 0.0
        if crossed and tracking:
            # On a moving set-point u* moves too: bisecting toward a past u* would stall u.
            self.crossings += 1
        elif crossed:
            # A bracket never narrower than the step that produced the crossing: with u pinned
            # at a universe edge both values coincide and the paper's bisection degenerates.
            self._narrow(self._u_side[-side], self.u, p.bracket_margin,
                         max(self._min_width, self.delta))
            self._stall = 0
        if side:
            self._u_side[side] = self.u

        # Filtered event-to-event change of the mean error, and its noise threshold.
        self._rate += self._alpha * ((ebar - ebar_prev) - self._rate)
        thr_e = p.noise_sigmas * sem
        thr_rate = p.noise_sigmas * math.hypot(sem, self._sem_prev)
        self._sem_prev = sem
        rate = self._rate
        s_sign = 0
        if abs(ebar) > thr_e and abs(rate) > thr_rate:
            s_sign = 1 if ebar * rate > 0 else -1

        if tracking:
            self._track(1 if rate_d > 0 else -1, ebar, ebar_prev, thr_e)
            return self._step(saturation)

        if self._refractory > 0:
            self._refractory -= 1
        elif s_sign > 0:
            self.mode = next_mode(self.mode, s_sign)
            self._refractory = p.refractory_events

        if not crossed:
            progressing = abs(ebar) <= p.progress_ratio * abs(ebar_prev)
            if abs(ebar) > thr_e and not progressing:
                if self._stall == 0:
                    self._stall_ref = abs(ebar_prev)
                self._stall += 1
            else:
                self._stall = 0
            if self._stall >= p.expand_after_events:
                # Over the whole stall the error's growth is measurable even where one
                # event's change drowns in noise: grown = wrong way (R3/R4), else too slow.
                if abs(ebar) - self._stall_ref > thr_rate and self._refractory == 0:
                    self.mode = -self.mode
                    self._refractory = p.refractory_events
                    self._stall = 0
                else:
                    self._expand()
        return self._step(saturation)

    def _track(self, d: int, ebar: float, ebar_prev: float, thr_e: float) -> None:
        """Moving set-point: the direction is the set-point's (eq. 46 takes b_hat = 1 > 0),
        and the law adapts the *rate* of u instead of reversing.

        Reversing on ``e * edot > 0`` is wrong here (SPEC §1.2): a growing lag means u moves
        too slowly, a growing lead that it moves too fast.  Behind the set-point (judged one
        plant lag ahead) delta grows by ``expand_factor`` (faster), ahead of it delta shrinks
        by the same factor (slower); no bisection, since u* moves with the set-point.
        """
        p = self.p
        self.mode = d
        self._refractory = 0
        self._stall = 0
        # The error one plant lag ahead (sliding variable e + T edot): acting on the present
        # error alone makes the rate overshoot by the lag and limit-cycle.
        pred = ebar + p.track_lead_events * (ebar - ebar_prev)
        if abs(pred) <= thr_e:
            self._place(self.delta)
        elif (pred > 0) == (d > 0):  # ahead of the set-point: slower
            self._place(max(self.delta / p.expand_factor, self._min_width / p.n_subsets))
        else:  # behind: faster
            self._expand()

    def _place(self, delta: float) -> None:
        """Universe of n subsets of width ``delta`` placed ahead of u in the current mode."""
        n = self.p.n_subsets
        if self.mode > 0:
            lo = self.u - delta
            hi = lo + n * delta
        else:
            hi = self.u + delta
            lo = hi - n * delta
        self._set_universe(*self._fit(lo, hi))

    def _expand(self) -> None:
        """Re-expansion: the bracket no longer holds u*, so grow delta ahead of u."""
        n = self.p.n_subsets
        self._place(min(self.delta * self.p.expand_factor, (self.u_max - self.u_min) / n))
        self._stall = 0
        self.expansions += 1

    def _step(self, saturation: int) -> float:
        if self.p.anti_windup and saturation == self.mode:
            self.events += 1
            return self.u  # pushing further into a saturated actuator only winds up
        return self._shift(self.mode)


@dataclass
class ScaledRCParams(RCParams):
    """:class:`RCParams` with the error-scaled law's own defaults (shorter events, a faster
    search): measured best on the rover's graded phases (``docs/results.md``)."""

    event_period_s: float = 0.2
    expand_after_events: int = 2


@register
class ScaledRCSMFLC(RCSMFLC):
    """RC-SMFLC with an error-scaled step (``rcsmflc-scaled``): an experimental variant.

    The rule base, the direction toward ``e = 0`` (eq. 46's ``b_hat = 1 > 0``) and the
    bracket of the paper's narrowing (eq. 44) are kept; what differs from ``rcsmflc`` is the
    size of a step.  Each event's step is ``delta = kappa |ebar|`` (the universe of ``n``
    subsets placed ahead of u with that width per subset), so the fuzzy gain shrinks as the
    output nears the set-point continuously, not only at crossings (the paper's "K_fuzz
    shrinks as the output approaches the set-point").  ``kappa`` is found by an exponential
    search and kept from one disturbance to the next:

    ``lead_events``
        the error should reach 0 within this many events (the diagonal ``e + T edot``); when
        it keeps its sign and would not, for ``expand_after_events`` events, ``kappa`` grows
        by ``expand_factor``;
    ``overshoot_ratio``
        an overshoot past ``e = 0`` larger than this fraction of the error before the
        crossing, within ``lead_events`` of it, divides ``kappa`` by ``expand_factor``
        (a settled loop's dither does not count: only steps set by ``kappa``);
    ``initial_error_frac``
        the first ``kappa`` makes the initial universe's step for an error of this fraction
        of the set-point;
    ``interpolate``
        each event's change of u is spread over the samples of the next period, so u
        changes at every sample instead of in steps.

    Not the default: with one setting it closes most of the rover's gap to the tuned PI but
    not the welding ramps (``docs/results.md`` has the figures).
    """

    name = "rcsmflc-scaled"
    Params = ScaledRCParams

    def reset(self) -> None:
        super().reset()
        # u changes at every sample: the hybrid must call update() per step, not per event
        self.samples_per_event = 0
        self._du = 0.0  # per-sample change of u toward the event's value (interpolate)
        self._y_d = 0.0
        self._kappa = math.nan  # step per unit of |ebar|, set at the first measurable error
        self._bracket = math.inf  # width of the last narrowed universe, until a new search
        self._peak = self._peak_before = 0.0  # largest |ebar| since / before the last crossing
        self._since_cross = 0
        self._k_limited = False  # the last step was set by kappa (not the floor or bracket)
        self._cut = True  # kappa already cut for the current crossing

    def update(self, y: float, y_d: float, yd_rate: float = 0.0, saturation: int = 0) -> float:
        """Per sample: add the error to the period's sums, move u along its ramp; at the
        period's end, one event."""
        e = y - y_d
        if (e - e) + (yd_rate - yd_rate) != 0.0:  # NaN if any input is NaN or inf
            return self._hold()
        self._y_d = y_d
        self._sum += e
        self._sq += e * e
        if yd_rate:
            self._rsum += yd_rate
        self._left -= 1
        if self._left:
            return self._limit(self.u + self._du) if self._du else self.u
        m = self._m
        ebar = self._sum / m
        sem = math.sqrt(max(self._sq / m - ebar * ebar, 0.0) / m)
        moving = self._rsum != 0.0
        self._sum = self._sq = self._rsum = 0.0
        self._left = m
        self._limit(self.u + self._du)  # the ramp's end: exactly the last event's value
        target = self._event_scaled(ebar, sem, moving, saturation)
        self._du = (target - self.u) / m if self.p.interpolate and m > 1 else 0.0
        return self._limit(self.u + self._du if self._du else target)

    def _event_scaled(self, ebar: float, sem: float, moving: bool, saturation: int) -> float:
        """One event: the direction toward e = 0, the step kappa |ebar|, kappa's search.
        On a moving set-point (``moving``) a crossing does not bound the step: u* moves."""
        p = self.p
        n = p.n_subsets
        ebar_prev = self._ebar_prev
        self._ebar_prev = ebar
        ae = abs(ebar)
        side = 1 if ebar > 0 else (-1 if ebar < 0 else 0)
        thr_e = p.noise_sigmas * sem
        thr_rate = p.noise_sigmas * math.hypot(sem, self._sem_prev)
        self._sem_prev = sem
        if ae <= thr_e or not side:
            self.events += 1
            return self.u  # no measurable error: no information, no move
        if self._kappa != self._kappa:
            self._kappa = self.delta / max(ae, p.initial_error_frac * abs(self._y_d))
        if ebar_prev == ebar_prev and ebar * ebar_prev < 0:  # a crossing of e = 0
            self.crossings += 1
            self._peak_before, self._peak = self._peak, 0.0
            self._since_cross = 0
            self._cut = False
            if not (moving and p.track_setpoint):
                # eq. (44): the bracket between the last values either side bounds the step
                lo, hi = sorted((self._u_side[-side], self.u))
                self._bracket = max((hi - lo) * (1 + 2 * p.bracket_margin), self._min_width)
            self._stall = 0
        self._peak = max(self._peak, ae)
        self._since_cross += 1
        if (not self._cut and self._k_limited and self._since_cross <= p.lead_events
                and self._peak > p.overshoot_ratio * self._peak_before):
            self._kappa /= p.expand_factor  # an overshoot kappa made: too high
            self._cut = True
        elif ebar_prev == ebar_prev and self._since_cross > p.lead_events:
            # the error keeps its sign and would not reach 0 within lead_events: too slow
            if (abs(ebar_prev) - ae + thr_rate) * p.lead_events < ae:
                self._stall += 1
                if self._stall >= p.expand_after_events:
                    self._kappa = max(self._kappa, self._min_width / n / ae) * p.expand_factor
                    self._bracket = math.inf
                    self.expansions += 1
                    self._stall = 0
            else:
                self._stall = 0
        self._u_side[side] = self.u
        self.mode = -side  # eq. (46): b_hat = 1 > 0, so u rises when y is below y_d
        span = self.u_max - self.u_min
        self._kappa = min(self._kappa, span / n / ae)
        d = min(self._kappa * ae, self._bracket / n, span / n)
        self._k_limited = d == self._kappa * ae and d > self._min_width / n
        self._place(max(d, self._min_width / n))
        return self._step(saturation)
