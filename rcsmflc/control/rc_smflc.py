"""The RC-SMFLC law of Section 4 (eqs. 41-46): paper-faithful and robust.

Both variants share the paper's structure:

* the sliding condition ``s = e * edot`` (eq. 43) with ``e = y - y_d``;
* rules R1-R4 (Section 4.2): converging (``s < 0``) keeps the direction of change of u,
  diverging (``s > 0``) reverses it (increase <-> decrease), see :func:`next_mode`;
* the change is realised by the fuzzy rule base ``IF u_k is U_i THEN u_{k+1} is U_{i+1}``
  (increase) or ``... U_{i-1}`` (decrease) over ``n`` subsets of the control universe,
  inferred with eq. (45) (:func:`rcsmflc.control.fuzzy.infer_shift`);
* narrowing (Fig. 18, eq. 44): at a crossing of the diagonal ``e = 0`` the universe becomes
  the interval between the last control value on either side of ``e = 0``, divided again
  into ``n`` subsets, so ``delta = width / n`` shrinks as the output nears the set-point;
* eq. (46): no model (``b_hat = 1, f_hat = 0, G = 1``), start from ``u0``.

``rcsmflc-faithful`` applies this at every sample, exactly as stated.  SPEC §1.2 lists how
that fails on real dynamics; ``rcsmflc`` (the default) keeps the rule base, eq. (45), the
narrowing of eq. (44) and eq. (46)'s ``b_hat = 1 > 0``, and judges them on the *predicted*
error instead of the present one.  Each remedy is a named parameter of :class:`RCParams`:

``event_period_s``
    time-scale separation: the law acts once per event period on the period's *mean* error,
    so noise averages out and the plant has time to answer;
``lead_s``
    the sliding variable is the diagonal ``sigma = e + H edot`` (H = ``lead_s`` plus half a
    period, the mean's age): for a first-order lag of time constant H it is the error the
    present u will settle to, so a crossing of ``sigma = 0`` brackets u* at once instead of a
    lag later (the paper's ``e = 0`` crossings come after the overshoot);
``noise_sigmas``
    sigma counts only beyond this many standard errors (noise estimated from successive
    differences, so a smooth trend is not mistaken for noise); below, no move;
``expand_factor``
    exponential search: when sigma keeps its sign and does not shrink, delta grows by this
    factor per event (re-expansion: the bracket no longer holds u*, the plant changed);
``landing``
    when sigma shrinks, the step is this fraction of the secant step that would land sigma
    on 0 (its progress per unit of u, measured over the last event), within a factor
    ``expand_factor`` of the last step: the search decelerates into u* instead of
    overshooting it, which keeps the control's total variation low;
``bracket_margin``
    at a crossing of sigma = 0 the universe becomes the bracket between the last values of u
    either side (eq. 44), widened by this fraction of its width on each side;
``lag_refractory``
    after a crossing the law does not widen its search until the plant has answered, for as
    many events as the plant's lag measured from the last crossings (events until sigma
    turned back); not on a moving set-point, where the growing error is the set-point's;
``lag_lead``
    the lead of sigma is at least the shortest of the last few lags measured (a disturbance
    only lengthens the apparent lag): a plant slower than ``lead_s`` gets the lead it needs;
``stretch_events`` / ``max_stretches``
    the event period set from the plant's measured lag: when the median of the last few lags
    spans this many events and the excursions between crossings do not decay (a limit cycle,
    a dead time the events are too short for; on a moving set-point, do not shrink at all),
    the period doubles, at most ``max_stretches`` times (0 = never; doublings by
    ``answer_stretch`` count);
``answer_stretch``
    the event period set from the plant's answer time, timed once: after the law's first
    move, the samples until the output leaves where it was are the plant's dead time plus
    one.  Events shorter than that judge moves the plant has not yet seen (the exponential
    search winds up through the dead time), so the period doubles until it is longer than
    the answer time, and the dead time is added to the lead; until the answer comes (for
    at most ``ANSWER_WAIT_EVENTS`` events), the law makes no second move.  Any change
    beyond rounding is an answer: a noisy output answers at once and is never stretched,
    because under noise the time to a *significant* answer measures the signal-to-noise
    ratio, not the plant;
``interpolate``
    each event's change of u is spread over the period's samples (u changes at every
    sample, as the design asks, instead of in steps the inner loop reacts to);
``anti_windup``
    while the actuator is saturated in the current direction, u is held, not pushed on;
``ramp_drift``
    on a moving set-point the input that holds it moves too (a ramp in y_d asks for a ramp
    in u), which a search for one fixed u* can only chase: after the first crossing, u and
    its universe move on by a learnt drift per event, the average of the law's own moves
    (an exponential mean, this the weight of the newest move), so the search works on what
    is left; off (the drift forgotten) while the set-point holds;
``ramp_takeback``
    when a moving set-point stops, the lead its ramp had built is taken back at once: behind
    a lag H, tracking a ramp needs u ahead of the input that holds the set-point by
    H du/dt, so u, its universe and the bracket's ends step back by the drift per event
    times the lead of sigma in events (the law's estimate of H), instead of the hold's search
    undoing it;
``ramp_lag_id``
    the plant's lag identified on a followed ramp, the one stretch of data in which the
    input has moved enough to show it: per event the period means of y and u, and at the
    ramp's stop the least-squares fit ``ybar_{j+1} = a ybar_j + b ubar_j + c`` over them
    gives the lag ``-T / ln a`` (a first-order lag's; for a slower plant the lags measured
    after crossings, which ``lag_lead`` follows, are the search's, not the plant's).  When
    it exceeds the lead of sigma more than ``LAG_ID_RATIO`` times, the lead becomes it: the
    take-back uses it, and so do the hold's search and later ramps (the lead is kept on a
    plant it roughly fits, for which it was chosen);
``hold_lag_id``
    the same fit while the set-point holds, at every event, from the hold's (or the step's)
    start: a step's search moves the input enough to show the lag too.  On a slow plant
    the lead of ``lead_s`` makes sigma cross 0 long before the output has answered, and
    the search then cycles around u* for as long as the run lasts (the welding model with a
    1 s lag, pole 0.99, at gain x5-x30).  The fit is believed only where u has moved, y
    rises with it and u explains most of y's motion (the rover's speed follows its PD loop
    and the grade, and is never fitted), and it raises the lead by at most ``LAG_ID_CAP``
    times, since a longer lead multiplies the noise sigma counts.  A fitted lag is the
    plant's lag: the dead time measured (``answer_stretch``) is added to it, as to
    ``lead_s``;
``rate_span_frac``
    sigma's rate is the change of the period mean over one event, so the noise sigma counts
    grows with the lead in events: behind a lead of many events (a fitted 1 s lag is 25 of
    them) a clear standing error hides under the threshold.  When the one-event sigma says
    nothing, the rate is read again over this fraction of the lead's events (at least 2;
    so only from a lead of 16 events at the shipped 1/8), whose noise is that many times
    smaller; a noise-free output is conclusive at once and never reads it;
``ramp_first_frac``
    a set-point that starts to move while the law has not yet moved asks for u to follow at
    the ramp's rate, not for a step (the error starts at 0): the first universe is this
    fraction as wide, so its first step too; the exponential search widens it if the error
    keeps growing;
``min_delta_frac``
    the floor of delta as a fraction of the actuator range: the settled law dithers by this
    much (its control total variation), the search starts from it.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import Literal

from ..config import require, show
from .base import Controller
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
    event_period_s, lead_s, noise_sigmas, expand_factor, landing, bracket_margin,
    lag_refractory, lag_lead, stretch_events, max_stretches, answer_stretch, interpolate,
    anti_windup, ramp_drift, ramp_takeback, ramp_lag_id, hold_lag_id, rate_span_frac,
    ramp_first_frac, min_delta_frac :
        The robust law's remedies (see the module docstring).
    initial_width_frac : float
        The robust law's first universe, as a fraction of the actuator range.
    """

    n_subsets: int = 7
    shape: Literal["triangular", "gaussian"] = "triangular"
    sigma_factor: float = 0.6
    u0: float | None = None
    initial_mode: Literal[1, -1] = 1
    universe_lo: float | None = None
    universe_hi: float | None = None
    event_period_s: float = 0.04
    lead_s: float = 0.1
    noise_sigmas: float = 3.0
    expand_factor: float = 2.0
    landing: float = 0.1
    bracket_margin: float = 0.5
    lag_refractory: bool = True
    lag_lead: bool = True
    stretch_events: int = 5
    max_stretches: int = 1
    answer_stretch: bool = True
    interpolate: bool = True
    anti_windup: bool = True
    ramp_drift: float = 0.02
    ramp_takeback: bool = True
    ramp_lag_id: bool = True
    hold_lag_id: bool = True
    rate_span_frac: float = 0.125
    ramp_first_frac: float = 0.25
    initial_width_frac: float = 0.1
    min_delta_frac: float = 1e-6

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
        # a lead of an hour is no lag of a plant this runs (and keeps sigma finite)
        require(0 <= self.lead_s <= MAX_EVENT_PERIOD_S, "lead_s",
                f"must be in [0, {MAX_EVENT_PERIOD_S:g}] s, got {show(self.lead_s)}")
        require(self.noise_sigmas >= 0, "noise_sigmas", "must be >= 0")
        require(1 <= self.expand_factor <= 100, "expand_factor",
                f"must be in [1, 100], got {show(self.expand_factor)}")
        require(0 <= self.landing <= 1, "landing", f"must be in [0, 1], got {show(self.landing)}")
        require(0 <= self.stretch_events <= 1000, "stretch_events",
                f"must be in [0, 1000] (0 = never), got {show(self.stretch_events)}")
        require(0 <= self.max_stretches <= 10, "max_stretches",
                f"must be in [0, 10], got {show(self.max_stretches)}")
        # 0.5 shipped; 1e308 made the narrowed universe inf - inf = NaN wide
        require(0 <= self.bracket_margin <= MAX_BRACKET_MARGIN, "bracket_margin",
                f"must be in [0, {MAX_BRACKET_MARGIN:g}], got {show(self.bracket_margin)}")
        # 0.02 shipped; the nominal ramps limit-cycle from about 0.08 (drift and search are
        # then two integrators in one loop; 0.06 still tracks)
        require(0 <= self.ramp_drift <= 1, "ramp_drift",
                f"must be in [0, 1] (0 = off), got {show(self.ramp_drift)}")
        require(0 <= self.rate_span_frac <= 1, "rate_span_frac",
                f"must be in [0, 1] (0 = off), got {show(self.rate_span_frac)}")
        require(0 < self.ramp_first_frac <= 1, "ramp_first_frac",
                f"must be in (0, 1] (1 = off), got {show(self.ramp_first_frac)}")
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


#: the measured lag forgets a long measurement by this factor per later crossing
LAG_DECAY = 0.9
#: excursions between crossings that shrink by less than this ratio are a limit cycle
CYCLE_RATIO = 0.5
#: on a moving set-point only excursions that do not shrink at all are: a search chasing a
#: ramp leaves a slowly decaying ripple, and longer events would track the ramp coarser
MOVING_CYCLE_RATIO = 1.0
#: an error beyond this many times the last excursion's peak (or the noise threshold, if
#: larger) is a new disturbance: the law stops waiting out the lag of the last crossing and
#: widens its search
NEW_EXCURSION_RATIO = 2.0
#: the lead follows the shortest of this many last lag measurements
LAG_WINDOW = 5
#: events the law waits, after its first move, for the plant's answer (``answer_stretch``)
#: before it searches on without it (a move below a deadband, a stuck output); 0.64 s at
#: the shipped 40 ms, 4x the answer of the 10-sample dead time the welding family has
ANSWER_WAIT_EVENTS = 16
#: events lengthened to cover a dead time (``answer_stretch``) raise ramp_drift's weight per
#: event with them, so the drift's time constant in seconds is kept (False: kept per event)
DRIFT_KEEPS_SECONDS = True
#: a predicted error below this fraction of |y_d| is rounding, not information: a plant
#: started at rest on its set-point reads 1e-14 off it, and a move then kicked it
ROUNDING_REL = 1e-12
#: ``ramp_lag_id`` / ``hold_lag_id``: the identified lag replaces the lead only beyond this
#: many times it (the lead the law has is kept on a plant it roughly fits).  Measured on the welding
#: family's ramps: the nominal plant's fit is 2.4x its lead, gain x30's 2.15x, the 0.99
#: pole's 4.3x.  With no gate most holds settle sooner (welding-ramp-down's in 0.11 s, not
#: 0.48) but some get worse (gain x30 ramp-down's hold IAE 0.41 -> 0.55), so the lead is
#: replaced only where it is decisively short
LAG_ID_RATIO = 3.0
#: ``ramp_lag_id`` / ``hold_lag_id``: events of a followed ramp or a hold the fit needs
LAG_ID_MIN_EVENTS = 20
#: the fit is believed only where the law's input explains the output: u must remove at
#: least this share of what a fit without it (``ybar_{j+1} = a ybar_j + c``) leaves.
#: Measured where a hold's fit passes LAG_ID_RATIO: 0.97-0.999 on the welding plants' steps;
#: at most 0.45 on the rover, whose speed follows the PD loop and the grade, not F_RC
LAG_ID_SHARE = 0.9
#: the fit needs the input and the output to have moved beyond this fraction of the
#: actuator range and of the output's mean: a plant held at rest on its set-point leaves
#: only the sums' rounding (centred variances of -7e-10 in welding-ramp-down's preheat on
#: the 0.9-pole plant, which, taken as data, fitted a 0.42 s lag and failed its ramp)
LAG_ID_MOVED_REL = 1e-6
#: the lead raised by an identified lag to at most this many times the lead it was (a
#: longer lead multiplies the noise sigma counts).  Measured on the 0.99 pole, 9 plants
#: (gain x0.25-x30, dead time 0-10 samples) noise-free: IAE summed 1,664 capped, 1,702 not
#: (gain x30 behind 3 samples settles in 4.7 s, not 8.6); and 5 of them x 4 seeds with
#: noise: about even (at 0.5 K/s 13 of 20 runs settle capped, 14 not; at 2 K/s 5 and 6)
LAG_ID_CAP = 3.5
#: ``rate_span_frac``: the longest span the rate is read over, events
RATE_SPAN_MAX_EVENTS = 16


class LagFit:
    """The plant's lag fitted on event-period means (``ramp_lag_id``, ``hold_lag_id``): the
    least squares of ``ybar_{j+1} = a ybar_j + b ubar_j + c``, from running sums, and the lag
    ``-T / ln a`` of a first-order plant with that pole."""

    def __init__(self) -> None:
        self.restart()

    def restart(self) -> None:
        """The sums emptied (a new ramp or hold, a new event period)."""
        self._s = [0.0] * 10
        self._prev = (math.nan, math.nan)

    def add(self, ybar: float, ubar: float) -> None:
        """One event's means of y and u (the pair they follow is the regression's row)."""
        yp, up = self._prev
        self._prev = (ybar, ubar)
        if yp != yp:
            return
        s = self._s
        s[0] += 1.0
        s[1] += yp
        s[2] += up
        s[3] += ybar
        s[4] += yp * yp
        s[5] += up * up
        s[6] += yp * up
        s[7] += yp * ybar
        s[8] += up * ybar
        s[9] += ybar * ybar

    def lag_s(self, period_s: float, u_range: float) -> float | None:
        """The fitted lag, s, or ``None`` where the fit is not believed: fewer than
        ``LAG_ID_MIN_EVENTS`` rows, u or y not moved beyond rounding, no excitation beyond
        a common trend, no pole in (0, 1), u not raising y (eq. 46's ``b_hat > 0``) or
        explaining less than ``LAG_ID_SHARE`` of y's motion.  At most the span fitted."""
        n, sy, su, sy1, syy, suu, syu, syy1, suy1, sy1y1 = self._s
        if n < LAG_ID_MIN_EVENTS:
            return None
        # centred normal equations of (a, b)
        cyy, cuu, cyu = syy - sy * sy / n, suu - su * su / n, syu - sy * su / n
        cyy1, cuy1 = syy1 - sy * sy1 / n, suy1 - su * sy1 / n
        if not (cuu > n * (LAG_ID_MOVED_REL * u_range) ** 2
                and cyy > n * (LAG_ID_MOVED_REL * sy / n) ** 2):
            return None  # nothing moved beyond what the sums' rounding leaves: no data
        det = cyy * cuu - cyu * cyu
        if not det > 1e-12 * cyy * cuu:  # no excitation beyond the ramp itself
            return None
        a = (cyy1 * cuu - cuy1 * cyu) / det
        if not 0.0 < a < 1.0:
            return None
        b = (cuy1 * cyy - cyy1 * cyu) / det
        c11 = sy1y1 - sy1 * sy1 / n
        sse, sse_without_u = c11 - a * cyy1 - b * cuy1, c11 - cyy1 * cyy1 / cyy
        if not (b > 0 and sse <= (1.0 - LAG_ID_SHARE) * sse_without_u):
            return None  # y does not follow u as a lag: not the plant's answer to the law
        # a lag longer than the span it was fitted on is not resolved by it
        return min(-period_s / math.log(a), n * period_s)


class RCSMFLC(_RCBase):
    """The robust RC-SMFLC (default): the paper's rule base on the predicted error.

    Per sample the error is summed and u moves along the ramp toward the last event's value
    (``interpolate``).  Per event (``event_period_s``), from the period's mean error ``ebar``:

    1. ``sigma = ebar + k (ebar - ebar_prev)``, ``k = (lead_s + T/2) / T``: the diagonal
       sliding variable, the error the present u settles to on a first-order lag; it counts
       only beyond ``noise_sigmas`` standard errors (behind a long lead, read again with the
       rate over a span of it: ``rate_span_frac``), else the event holds u;
    2. the direction is the one that drives sigma to 0 (eq. 46: ``b_hat = 1 > 0``, u up when
       y is predicted below y_d);
    3. a change of sign of sigma is a crossing: the universe narrows to the bracket of the
       last u either side (eq. 44, widened by ``bracket_margin``), delta = width / n;
    4. otherwise the step adapts: sigma shrinking gives ``landing`` times the secant step that
       would land it on 0; sigma not shrinking widens the search by ``expand_factor``, unless
       the plant has not yet answered the last crossing (``lag_refractory``);
    5. the rule base (eq. 45) moves u by one subset of the universe placed ahead of u.
    6. on a moving set-point, once it has crossed, the target moves on by the drift learnt
       from the law's own moves (``ramp_drift``), and the plant's lag is fitted on the
       period means (``ramp_lag_id``); when it stops, the lead the ramp built is taken
       back (``ramp_takeback``); while it holds, the lag is fitted too (``hold_lag_id``).

    ``events`` counts the events, ``crossings`` the crossings of sigma = 0, ``expansions``
    the search's widenings, ``stretches`` the doublings of the event period; ``lag_events`` is
    the lag measured (events), ``sigma`` the last sliding variable.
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
        self._dead_s = 0.0  # the dead time measured, s (added to the lead: answer_stretch)
        self._fit_lag_s = 0.0  # ramp_lag_id / hold_lag_id: the lag identified, s
        self._k0 = self._k = self._lead_events()
        self._lags: deque[int] = deque(maxlen=LAG_WINDOW)
        self._sum = self._sq = 0.0
        self._ysum = self._usum = 0.0  # ramp_lag_id: sums of y and u while moving
        self._nsum = 0
        self._lag_fit = LagFit()
        self._moving = False
        self._fit_moving = False  # the fit's data are a ramp's (else a hold's)
        self._u_first = self.u  # the period's first input: with its last, the period's mean
        self._e_last = math.nan
        self._left = self._m
        self._du = 0.0
        self._drift = 0.0
        self._drift_weight = p.ramp_drift
        self._cold = True  # the law has not moved yet (ramp_first_frac)
        # answer_stretch: the first move not yet made / its answer awaited
        self._unmoved = p.answer_stretch
        self._awaiting = self._answer_due = False
        self._y_ref = self._answer_thr = 0.0
        self._waited = self._waited_events = 0
        self.answer_samples = 0
        self._ebar_prev = math.nan
        self._sem_prev = 0.0
        # rate_span_frac: the last events' (ebar, sem)
        self._hist: deque[tuple[float, float]] = deque(maxlen=RATE_SPAN_MAX_EVENTS)
        self._side = 0
        self._sigma_prev = math.nan
        self._moved = 0.0
        self._since = 0
        self._lag_open = False
        self._u_side = {1: self.u, -1: self.u}
        self.sigma = math.nan
        self.lag_events = 1.0
        self.expansions = 0
        self.stretches = 0
        self._peak = self._peak_last = self._peak_before = self._peak_same = 0.0

    def update(self, y: float, y_d: float, yd_rate: float = 0.0, saturation: int = 0) -> float:
        """Per sample: add the error to the period's sums, move u along its ramp; at the
        period's end, one event.  The base class's update, kept to a few operations between
        events because the rover calls it at every physics step."""
        e = y - y_d
        if (e - e) + (yd_rate - yd_rate) != 0.0:  # NaN if any input is NaN or inf
            return self._hold()
        if self._awaiting:
            self._watch_answer(y)
        self._sum += e
        d = e - self._e_last
        self._e_last = e
        if d == d:
            self._sq += d * d
        if yd_rate:
            self._moving = True
            # ramp_lag_id's period means: y and the input it answers (u before this
            # sample's move), on a moving set-point only (the rover's loop never pays)
            self._ysum += y
            self._usum += self.u
            self._nsum += 1
        self._left -= 1
        if self._left:
            if self._du:
                # between two values within the limits: the ramp needs no clip
                self.u += self._du
            return self.u
        m = self._m
        ebar = self._sum / m
        # noise from successive differences: a smooth trend within the period is not noise
        sem = math.sqrt(0.5 * self._sq) / m
        moving = self._moving
        n_mov = self._nsum
        ybar, ubar = (self._ysum / n_mov, self._usum / n_mov) if n_mov else (0.0, 0.0)
        self._sum = self._sq = self._ysum = self._usum = 0.0
        self._nsum = 0
        self._moving = False
        # the ramp's end: one step past the last event's target (the per-sample steps have
        # reached it), so each event moves u by (m + 1) / m of the step it chose.  The law's
        # gains were set with this; ending exactly on the target measured worse (rover
        # graded IAE 1.50x the PI's against 1.29x, noisy settling 5.7 s against 2.9,
        # welding-step IAE 19.7 against 17.2)
        self._limit(self.u + self._du)
        target = self._event(ebar, sem, moving, saturation, abs(y_d))
        if moving and self.p.ramp_drift and self.crossings:
            if self.p.ramp_lag_id:
                self._lag_fit.add(ybar, ubar)
            target = self._follow(target)
        else:
            if self._drift and self.p.ramp_takeback:
                if self.p.ramp_lag_id:
                    self._identified_lag()
                target = self._take_back(target)
            self._drift = 0.0
            if self.p.hold_lag_id and not moving:
                if self._fit_moving:
                    self._lag_fit.restart()  # a hold's fit starts where the ramp's ended
                # u moves linearly within the period (``interpolate``), so its mean is the
                # mean of its ends: no per-sample sums on a holding set-point (its last end is
                # the ramp's end, a step later than the ramp's per-sample means take it)
                self._lag_fit.add(ebar + y_d, 0.5 * (self._u_first + self.u))
                self._identified_lag()
            else:
                self._lag_fit.restart()
        self._fit_moving = moving
        if self._answer_due:
            self._answer_due = False
            self._set_from_answer()
        if self._unmoved and self._clip(target) != self.u:
            # the first move the actuator makes: time the plant's answer to it
            # (``answer_stretch``); any change beyond rounding is one, so a noisy output
            # answers at once and is never stretched
            self._unmoved, self._awaiting = False, True
            self._y_ref, self._answer_thr = y, ROUNDING_REL * abs(y_d)
        # a stretch in this event (``_measure_lag``, ``_set_from_answer``) makes the next
        # period, and its mean, longer
        m = self._left = self._m
        self._du = (target - self.u) / m if self.p.interpolate and m > 1 else 0.0
        out = self._limit(self.u + self._du if self._du else target)
        self._u_first = out
        return out

    def _event(self, ebar: float, sem: float, moving: bool, saturation: int,
               y_d_abs: float) -> float:
        """One event (steps 1-5 of the class docstring); returns the new target of u."""
        p = self.p
        n = p.n_subsets
        prev, self._ebar_prev = self._ebar_prev, ebar
        sem_prev, self._sem_prev = self._sem_prev, sem
        if self._cold and moving:
            # a ramp from rest: its first step as small as the rate it asks for (not a step's)
            self._cold = False
            width = p.ramp_first_frac * (self.universe_hi - self.universe_lo)
            self._set_universe(*self._fit(self.u - 0.5 * width, self.u + 0.5 * width))
        if prev != prev:  # first event: no rate yet
            sigma, side = ebar, self._judge(ebar, sem, y_d_abs)
        else:
            sigma, side = self._predict(ebar, sem, prev, sem_prev, 1, y_d_abs)
        # rate_span_frac: a rate lost in noise is read again over a span of the lead
        hist = self._hist
        span = min(len(hist), int(self._k * p.rate_span_frac))
        if not side and span > 1:
            e_then, sem_then = hist[-span]
            sig_span, side = self._predict(ebar, sem, e_then, sem_then, span, y_d_abs)
            if side:
                sigma = sig_span
        hist.append((ebar, sem))
        self.sigma = sigma
        if not side:  # no measurable prediction: no information, no move
            self.events += 1
            self._moved = 0.0
            return self.u
        if self._awaiting:
            self._waited_events += 1
            if self._waited_events <= ANSWER_WAIT_EVENTS:
                # the plant has not answered the first move yet: the error says nothing of
                # the law's action, so no second move (``answer_stretch``) winds up the
                # dead time
                self.events += 1
                self._moved = 0.0
                return self.u
            self._awaiting = False  # no answer at all: searched as before, nothing timed
        self.mode = -side  # eq. (46): b_hat = 1 > 0, so u rises when y is predicted below y_d
        self._since += 1
        self._peak = max(self._peak, abs(ebar))
        if self._side and side != self._side:
            # the excursion just ended, and the last one on the same side (two crossings ago)
            self._peak_same, self._peak_before = self._peak_before, self._peak_last
            self._peak_last, self._peak = self._peak, 0.0
            self._narrow(self._u_side[-side], self.u, p.bracket_margin, self._min_width)
            self._since = 0
            self._lag_open = True
        elif self._side:
            progress = abs(self._sigma_prev) - abs(sigma)
            if progress > 0 and self._lag_open:
                self._measure_lag(moving)
            outgrown = abs(ebar) > NEW_EXCURSION_RATIO * max(self._peak_last,
                                                             p.noise_sigmas * sem)
            if progress <= 0 and p.lag_refractory and not moving \
                    and self._since <= self.lag_events and not outgrown:
                # the plant has not answered the crossing yet: wait (unless the error has
                # outgrown the last excursion: a new disturbance, not the old one's lag)
                d = self.delta
            elif progress > 0 and self._moved > 0:
                # secant on sigma(u): a fraction of the step that would land sigma on 0
                d = p.landing * abs(sigma) * self._moved / progress
                d = min(max(d, self.delta / p.expand_factor), self.delta * p.expand_factor)
            else:
                d = self.delta * p.expand_factor  # no progress: widen the search
                self.expansions += 1
            self._place(min(max(d, self._min_width / n), (self.u_max - self.u_min) / n))
        self._sigma_prev = sigma
        self._side = side
        self._u_side[side] = self.u
        if p.anti_windup and saturation == self.mode:
            self.events += 1  # pushing further into a saturated actuator only winds up
            self._moved = 0.0
            return self.u
        target = self._shift(self.mode)
        if (target - self.u) * self.mode < 0:
            # the universe, fitted against an actuator limit, left u beyond its outermost
            # operating point, where the rule base's step points back: step toward the limit
            target = self._clip(self.u + self.mode * self.delta)
        self._moved = abs(target - self.u)
        self._cold = False
        return target

    def _predict(self, ebar: float, sem: float, e_then: float, sem_then: float, span: int,
                 y_d_abs: float) -> tuple[float, int]:
        """Sigma from the rate over the last ``span`` events (``ebar`` then ``e_then``), and
        its side: +-1 beyond ``noise_sigmas`` of its standard error, else 0."""
        k = self._k / span
        sigma = ebar + k * (ebar - e_then)
        return sigma, self._judge(sigma, math.hypot((1.0 + k) * sem, k * sem_then), y_d_abs)

    def _judge(self, sigma: float, sem_s: float, y_d_abs: float) -> int:
        """+1 / -1 where sigma is beyond ``noise_sigmas`` standard errors ``sem_s`` (and beyond
        rounding), 0 where it says nothing."""
        thr = max(self.p.noise_sigmas * sem_s, ROUNDING_REL * y_d_abs)
        return 1 if sigma > thr else (-1 if sigma < -thr else 0)

    def _follow(self, target: float) -> float:
        """``ramp_drift``: the event's target, its universe and the bracket's ends moved on
        by the drift learnt so far; the drift then learns this event's whole move."""
        d = self._drift
        if d:
            self._move_bracket(d)
        out = self._clip(target + d)
        self._drift = d + self._drift_weight * (out - self.u - d)
        return out

    def _take_back(self, target: float) -> float:
        """``ramp_takeback``: the set-point has stopped; u, its universe and the bracket's
        ends step back by the lead the ramp had built, the drift per event times the lead
        of sigma in events."""
        back = self._k * self._drift
        self._move_bracket(-back)
        return self._clip(target - back)

    def _identified_lag(self) -> None:
        """At a ramp's stop (``ramp_lag_id``) or at every event of a hold (``hold_lag_id``):
        if the fit's lag is more than ``LAG_ID_RATIO`` times the lead of sigma beyond the
        dead time measured, the lead becomes it plus the dead time, at most ``LAG_ID_CAP``
        times what it was (for the take-back and the hold after it, and what follows)."""
        period_s = self._m * self.dt_s
        lag_s = self._lag_fit.lag_s(period_s, self.u_max - self.u_min)
        if lag_s is None:
            return
        # the fit is a lag: compared with, and added to, the lead beyond the dead time
        # measured (on the 0.99 pole behind 10 samples: fit 1.17 s, lead 0.48 s of which
        # 0.1 s is the dead time)
        lag_lead_s = self._k * period_s - self._dead_s
        if lag_s + 0.5 * period_s > LAG_ID_RATIO * lag_lead_s:
            lag_s = min(lag_s, LAG_ID_CAP * lag_lead_s)
            self._fit_lag_s = min(lag_s, MAX_EVENT_PERIOD_S)  # lead_s's bound
            self._raise_lead()

    def _move_bracket(self, d: float) -> None:
        """The universe and the bracket's ends (the last u either side) moved by ``d``."""
        self.universe_lo += d
        self.universe_hi += d
        self._u_side[1] += d
        self._u_side[-1] += d

    def _watch_answer(self, y: float) -> None:
        """``answer_stretch``, per sample after the first move until y leaves where it was:
        the samples that takes are the answer time, the dead time plus one sample (applied
        by :meth:`_set_from_answer` at the period's end)."""
        self._waited += 1
        if abs(y - self._y_ref) > self._answer_thr:
            self._awaiting = False
            self.answer_samples = self._waited
            self._answer_due = self._waited > 1

    def _set_from_answer(self) -> None:
        """The period doubled until it is longer than the answer time (an event no longer
        judges a move the plant has not yet answered), the dead time added to the lead."""
        self._dead_s = (self.answer_samples - 1) * self.dt_s
        m = self._m
        while self._m <= self.answer_samples and self._m * self.dt_s * 2 <= MAX_EVENT_PERIOD_S:
            self._stretch()
        # events longer for a dead time, not for a slow plant (the lag's stretch): the drift
        # keeps its time constant in seconds, so its weight per event grows with the period
        if DRIFT_KEEPS_SECONDS:
            self._drift_weight = min(1.0, self.p.ramp_drift * self._m / m)
        self._raise_lead()

    def _raise_lead(self) -> None:
        """The least lead recomputed (a dead time or a lag measured); the lead kept if longer."""
        self._k0 = self._lead_events()
        self._k = max(self._k0, self._k)

    def _lead_events(self) -> float:
        """The lead of sigma in events, at least: ``lead_s`` (or the lag identified, if
        longer) and the dead time measured, plus half a period (the mean of a period is half a
        period old)."""
        period_s = self._m * self.dt_s
        lead_s = max(self.p.lead_s, self._fit_lag_s) + self._dead_s
        return (lead_s + 0.5 * period_s) / period_s

    def _stretch(self) -> None:
        """The event period doubles; the lead (in events) and the lag measured follow."""
        self._m *= 2
        self._drift *= 2.0  # a move per event: the same rate of u
        self._k0 = self._lead_events()
        self._k = max(self._k0, 0.5 * self._k)
        self._lags.clear()
        self._hist.clear()
        self._lag_fit.restart()  # the fit is per event period
        self.lag_events = max(1.0, 0.5 * self.lag_events)
        self.stretches += 1

    def _measure_lag(self, moving: bool) -> None:
        """Sigma turned back after a crossing: the events since are the plant's lag.  It sets
        the refractory period (``lag_events``), the lead (``lag_lead``) and, when long and the
        loop cycles, the event period (``stretch_events``)."""
        p = self.p
        self._lag_open = False
        self.lag_events = max(self.lag_events * LAG_DECAY, float(self._since))
        self._lags.append(self._since)
        if p.lag_lead:
            # the lead covers at least the shortest recent lag: a disturbance only lengthens
            # the apparent lag, the plant's own is the lower envelope
            self._k = max(self._k0, float(min(self._lags)))
        cycle_ratio = MOVING_CYCLE_RATIO if moving else CYCLE_RATIO
        if (p.stretch_events and len(self._lags) == self._lags.maxlen
                and sorted(self._lags)[len(self._lags) // 2] >= p.stretch_events
                and self._peak_last >= cycle_ratio * self._peak_same
                and self.stretches < p.max_stretches
                and self._m * self.dt_s * 2 <= MAX_EVENT_PERIOD_S):
            # the median lag spans several events and the excursions do not decay: events
            # too short for the plant, twice as long
            self._stretch()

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
