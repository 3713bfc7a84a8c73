"""The parameters of both RC-SMFLC laws, and what each remedy of the robust one is for.

The faithful law (:mod:`rcsmflc.control.rc_faithful`) reads ``n_subsets``, ``shape``,
``sigma_factor``, ``u0``, ``initial_mode``, ``universe_lo/hi``, ``iteration_period_s`` and
``operating_points`` only (the last two: the paper's open readings).  SPEC §1.2 lists how
that law fails on real dynamics; the robust law (:mod:`rcsmflc.control.rc_smflc`) keeps the
rule base, eq. (45), the narrowing of eq. (44) and eq. (46)'s ``b_hat = 1 > 0``, and judges
them on the *predicted* error instead of the present one.  Each remedy is a named parameter
of :class:`RCParams`, switchable on its own (``tools/ablation.py`` switches each off in turn):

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
``ramp_gain``
    a set-point that curves (a parabola, a sine) changes the slope u must follow at every
    event, and a mean of the moves per event lags the change of slope (the last of eight
    ramps of growing slope ended 1.6 % of the range behind): the drift is learnt instead per
    unit of the set-point's change (a gain, du/dy_d, the plant's inverse DC gain, by
    normalised least mean squares at ``ramp_drift``'s weight), and each event's drift is that
    gain times the set-point's change over the event at its latest rate (the controller's
    ``yd_rate``).  On a ramp (a constant change) it is the per-event mean; off, the per-event
    mean;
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

from dataclasses import dataclass
from typing import Literal

from ..config import require, show
from .fuzzy import MAX_SUBSETS

#: longest event period of the robust law, s
MAX_EVENT_PERIOD_S = 3600.0
#: widest bracket margin (fraction of the bracket's width added on each side)
MAX_BRACKET_MARGIN = 10.0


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
    anti_windup, ramp_drift, ramp_gain, ramp_takeback, ramp_lag_id, hold_lag_id, rate_span_frac,
    ramp_first_frac, min_delta_frac :
        The robust law's remedies (see the module docstring).
    initial_width_frac : float
        The robust law's first universe, as a fraction of the actuator range.
    iteration_period_s : float or None
        The faithful law only: how long one iteration of Section 4 lasts, s.  The paper does
        not say.  ``None`` (default): one sample, the reading in which every sample is an
        iteration; a longer period holds u between iterations, as Section 5.2 reads
        ("between two successive iterations ... the same control signal u_k") and Section
        6.1 counts them ("the number of iterations k indicates the number of different
        control events").  Rounded to whole samples, at least one.
    operating_points : {"centres", "nodes"}
        Where the operating points (the subsets' peaks) sit on the universe, which the
        paper divides "in n equal segments" (Section 4.3) without saying where on them:
        ``"centres"`` (default), the n segments' centres, so the universe's ends lie half a
        step beyond its outer operating points and u never reaches them; ``"nodes"``, the
        n + 1 ends of the segments, so u reaches both ends (the bracket of eq. 44 holds u*
        and the search can land on it).  Both laws read it.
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
    ramp_gain: bool = True
    ramp_takeback: bool = True
    ramp_lag_id: bool = True
    hold_lag_id: bool = True
    rate_span_frac: float = 0.125
    ramp_first_frac: float = 0.25
    initial_width_frac: float = 0.1
    min_delta_frac: float = 1e-6
    iteration_period_s: float | None = None
    operating_points: Literal["centres", "nodes"] = "centres"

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
        if self.iteration_period_s is not None:
            require(0 < self.iteration_period_s <= MAX_EVENT_PERIOD_S, "iteration_period_s",
                    f"must be in (0, {MAX_EVENT_PERIOD_S:g}] s (or left out: one sample), got "
                    f"{show(self.iteration_period_s)}")
