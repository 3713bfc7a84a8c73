"""The robust RC-SMFLC (``rcsmflc``, the default): the paper's core on the predicted error.

The paper's law, rules R1-R4, eq. (45)'s inference and eq. (44)'s narrowing, is
:mod:`rcsmflc.control.rc_core`; that alone, with the paper's two open readings as
parameters (how long an iteration lasts, where the operating points sit), is
:class:`FaithfulRCSMFLC` (:mod:`rcsmflc.control.rc_faithful`).  SPEC §1.2 lists how that
fails on real dynamics; this law keeps the core and eq. (46)'s ``b_hat = 1 > 0`` and acts
once per event on the *predicted* error, through four parts, each answering one question:

* :class:`~rcsmflc.control.rc_sigma.SigmaPredictor`: where will the present u leave the
  output, and is that measurably off the set-point?  (``lead_s``, ``noise_sigmas``,
  ``rate_span_frac``)
* :class:`~rcsmflc.control.rc_search.BracketSearch`: has sigma crossed 0 (narrow), and if
  not, how wide is the next subset?  (``expand_factor``, ``landing``, ``bracket_margin``,
  ``lag_refractory``, ``min_delta_frac``)
* :class:`~rcsmflc.control.rc_timing.PlantTiming`, :class:`~rcsmflc.control.rc_timing.AnswerTime`
  and :class:`~rcsmflc.control.rc_timing.LagFit`: how long does the plant take to answer,
  so how long is an event and how far ahead must sigma look?  (``event_period_s``,
  ``lag_lead``, ``stretch_events`` / ``max_stretches``, ``answer_stretch``, ``ramp_lag_id``,
  ``hold_lag_id``)
* :class:`~rcsmflc.control.rc_setpoint.SetpointDrift`: how far must u move on per event to
  follow a moving set-point, and take back when it stops?  (``ramp_drift``, ``ramp_gain``,
  ``ramp_takeback``)

The law itself keeps the per-sample path (sums, ``interpolate``), ``anti_windup`` and
``ramp_first_frac``, and calls the parts in order at each event.  What each remedy is for:
:mod:`rcsmflc.control.rc_params`.
"""

from __future__ import annotations

import math

from .rc_core import RCCore, next_mode
from .rc_faithful import FaithfulRCSMFLC
from .rc_params import RCParams
from .rc_search import BracketSearch
from .rc_setpoint import SetpointDrift
from .rc_sigma import SigmaPredictor
from .rc_timing import AnswerTime, LagFit, PlantTiming

__all__ = ["FaithfulRCSMFLC", "LagFit", "RCParams", "RCSMFLC", "next_mode"]


class RCSMFLC(RCCore):
    """The robust RC-SMFLC (default): the paper's rule base on the predicted error.

    Per sample the error is summed and u moves along the ramp toward the last event's value
    (``interpolate``).  Per event (``event_period_s``), from the period's mean error ``ebar``:

    1. ``sigma = ebar + k (ebar - ebar_prev)``, ``k = (lead_s + T/2) / T``: the diagonal
       sliding variable, the error the present u settles to on a first-order lag; it counts
       only beyond ``noise_sigmas`` standard errors (behind a long lead, read again with the
       rate over a span of it: ``rate_span_frac``), else the event holds u
       (:class:`~rcsmflc.control.rc_sigma.SigmaPredictor`);
    2. the direction is the one that drives sigma to 0 (eq. 46: ``b_hat = 1 > 0``, u up when
       y is predicted below y_d);
    3. a change of sign of sigma is a crossing: the universe narrows to the bracket of the
       last u either side (eq. 44, widened by ``bracket_margin``), delta = width / n;
    4. otherwise the step adapts: sigma shrinking gives ``landing`` times the secant step that
       would land it on 0; sigma not shrinking widens the search by ``expand_factor``, unless
       the plant has not yet answered the last crossing (``lag_refractory``)
       (:class:`~rcsmflc.control.rc_search.BracketSearch`; the lag it waits for, and the
       event period and lead it sets, :class:`~rcsmflc.control.rc_timing.PlantTiming`);
    5. the rule base (eq. 45) moves u by one subset of the universe placed ahead of u.
    6. on a moving set-point, once it has crossed, the target moves on by the drift learnt
       from the law's own moves (``ramp_drift``; per unit of the set-point's change,
       ``ramp_gain``, so it follows a curve), and the plant's lag is fitted on the
       period means (``ramp_lag_id``); when it stops, the lead the ramp built is taken
       back (``ramp_takeback``); while it holds, the lag is fitted too (``hold_lag_id``)
       (:class:`~rcsmflc.control.rc_setpoint.SetpointDrift`,
       :class:`~rcsmflc.control.rc_timing.LagFit`).

    ``events`` counts the events, ``crossings`` the crossings of sigma = 0, ``expansions``
    the search's widenings, ``stretches`` the doublings of the event period; ``lag_events`` is
    the lag measured (events), ``answer_samples`` the first move's answer time (samples, 0
    where not timed), ``sigma`` the last sliding variable.
    """

    name = "rcsmflc"
    Params = RCParams
    # the law's own state in slots: with the base class's 14 attributes, 34 in the instance's
    # dict would pass CPython's 30 shared keys, and every attribute access would turn into a
    # dict lookup (~20 % slower, measured: most of an event is attribute access)
    __slots__ = ("_predictor", "_search", "_timing", "_answer", "_answer_watch", "_ramp",
                 "_rate", "_sum", "_sq", "_ysum", "_usum", "_nsum", "_moving", "_fit_moving",
                 "_u_first", "_e_last", "_left", "_du", "_cold", "_u_side")

    def reset(self) -> None:
        p = self.p
        self._reset_common(p.u0)
        self.mode = p.initial_mode
        span = self.u_max - self.u_min
        self._set_universe(*self._initial_universe(p.initial_width_frac * span))
        self._predictor = SigmaPredictor(p.noise_sigmas, p.rate_span_frac)
        self._search = BracketSearch(p, span)
        self._timing = PlantTiming(p, self.dt_s, span)
        self._answer = AnswerTime(p.answer_stretch)
        # the first move's answer awaited: its watch, called per sample (else None)
        self._answer_watch = None
        self._ramp = SetpointDrift(p.ramp_drift, p.ramp_gain)
        self._rate = 0.0  # the set-point's last rate while moving (ramp_gain)
        self._sum = self._sq = 0.0
        self._ysum = self._usum = 0.0  # ramp_lag_id: sums of y and u while moving
        self._nsum = 0
        self._moving = False
        self._fit_moving = False  # the fit's data are a ramp's (else a hold's)
        self._u_first = self.u  # the period's first input: with its last, the period's mean
        self._e_last = math.nan
        self._left = self._timing.m
        self._du = 0.0
        self._cold = True  # the law has not moved yet (ramp_first_frac)
        self._u_side = {1: self.u, -1: self.u}  # the bracket's ends: the last u either side
        self.sigma = math.nan

    # -- inspection: the parts' counters -------------------------------------------------
    @property
    def expansions(self) -> int:
        """The search's widenings (``expand_factor``)."""
        return self._search.expansions

    @property
    def stretches(self) -> int:
        """The doublings of the event period."""
        return self._timing.stretches

    @property
    def lag_events(self) -> float:
        """The lag measured after crossings, events (the refractory period)."""
        return self._timing.lag_events

    @property
    def answer_samples(self) -> int:
        """The first move's answer time, samples (0: not timed)."""
        return self._answer.samples

    # -- per sample --------------------------------------------------------------------------
    def update(self, y: float, y_d: float, yd_rate: float = 0.0, saturation: int = 0) -> float:
        """Per sample: add the error to the period's sums, move u along its ramp; at the
        period's end, one event.  The base class's update, kept to a few operations between
        events because the rover calls it at every physics step."""
        e = y - y_d
        if (e - e) + (yd_rate - yd_rate) != 0.0:  # NaN if any input is NaN or inf
            return self._hold()
        if self._answer_watch and self._answer_watch(y):
            self._answer_watch = None  # answered (answer_stretch)
        self._sum += e
        d = e - self._e_last
        self._e_last = e
        if d == d:
            self._sq += d * d
        if yd_rate:
            self._moving = True
            self._rate = yd_rate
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
        m = self._timing.m
        ebar = self._sum / m
        # noise from successive differences: a smooth trend within the period is not noise
        sem = math.sqrt(0.5 * self._sq) / m
        self._sum = self._sq = 0.0
        moving = self._moving
        if moving:  # the ramp's sums, touched only while the set-point moves
            n_mov = self._nsum
            ybar, ubar = self._ysum / n_mov, self._usum / n_mov
            self._ysum = self._usum = 0.0
            self._nsum = 0
            self._moving = False
        else:
            ybar = ubar = 0.0
        return self._event(ebar, sem, moving, ybar, ubar, saturation, y, y_d)

    # -- per event: the parts in order ------------------------------------------------------
    def _event(self, ebar: float, sem: float, moving: bool, ybar: float, ubar: float,
               saturation: int, y: float, y_d: float) -> float:
        """One event, from the period's mean error ``ebar`` (standard error ``sem``) and, on a
        moving set-point, the means ``ybar``, ``ubar``: steps 1-6 of the class docstring, the
        first move's answer timed, the next period's ramp; the output."""
        # the ramp's end: one step past the last event's target (the per-sample steps have
        # reached it), so each event moves u by (m + 1) / m of the step it chose.  The law's
        # gains were set with this; ending exactly on the target measured worse (rover
        # graded IAE 1.50x the PI's against 1.29x, noisy settling 5.7 s against 2.9,
        # welding-step IAE 19.7 against 17.2)
        self._limit(self.u + self._du)
        if self._cold and moving:
            self._ramp_from_rest()
        # 1. the error the present u settles to, where measurable (SigmaPredictor)
        sigma, side = self._predictor.predict(ebar, sem, self._timing.k, abs(y_d))
        self.sigma = sigma
        if side and self._answer_watch:
            if self._answer.keep_waiting():
                # the plant has not answered the first move yet: the error says nothing of
                # the law's action, so no second move (``answer_stretch``) winds up the
                # dead time
                side = 0
            else:
                self._answer_watch = None  # no answer at all: searched as before, nothing timed
        if side:
            target = self._move(sigma, side, ebar, sem, moving, saturation)  # steps 2-5
        else:  # no measurable prediction (or no answer yet): no information, no move
            self.events += 1
            self._search.moved = 0.0
            target = self.u
        target = self._follow_set_point(target, ebar, ybar, ubar, moving, y_d)
        answer = self._answer
        if answer.due or answer.unmoved:
            self._time_answer(target, y, y_d)
        # the next period's ramp toward the target (``interpolate``); a stretch in this event
        # (``_stretch``) makes the next period, and its mean, longer
        m = self._left = self._timing.m
        du = self._du = (target - self.u) / m if self.p.interpolate and m > 1 else 0.0
        out = self._u_first = self._limit(self.u + du if du else target)
        return out

    def _move(self, sigma: float, side: int, ebar: float, sem: float, moving: bool,
              saturation: int) -> float:
        """Steps 2-5 where sigma (1.) is measurable on ``side``: the direction, the search's
        step (:class:`BracketSearch`) and the inference; the new target of u (u itself where
        the actuator saturates that way)."""
        # eq. (46): b_hat = 1 > 0, so u rises when y is predicted below y_d
        mode = self.mode = -side
        u, search = self.u, self._search  # u holds until the target (the universe moves)
        d = search.step(sigma, side, ebar, sem, self.delta, moving, self._timing.lag_events)
        if search.crossed:  # eq. (44): the universe narrows to the bracket
            self._narrow(self._u_side[-side], u, self.p.bracket_margin, search.min_width)
        elif d is not None:
            if search.answered and self._timing.measure_lag(search.since, search.peak_last,
                                                            search.peak_same, moving):
                self._stretch()
            self._place(d)
        self._u_side[side] = u
        if self.p.anti_windup and saturation == mode:
            self.events += 1  # pushing further into a saturated actuator only winds up
            search.moved = 0.0
            return u
        target = self._shift(mode)
        if (target - u) * mode < 0:
            # the universe, fitted against an actuator limit, left u beyond its outermost
            # operating point, where the rule base's step points back: step toward the limit
            target = self._clip(u + mode * self.delta)
        search.moved = abs(target - u)
        self._cold = False
        return target

    def _ramp_from_rest(self) -> None:
        """``ramp_first_frac``: a ramp from rest, its first step as small as the rate it asks
        for (not a step's)."""
        self._cold = False
        width = self.p.ramp_first_frac * (self.universe_hi - self.universe_lo)
        self._set_universe(*self._fit(self.u - 0.5 * width, self.u + 0.5 * width))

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

    def _stretch(self) -> None:
        """The event period doubles: the timing's own (period, lead, lags, fit), the drift per
        event and the predictor's span of past periods follow."""
        self._timing.stretch()
        self._ramp.stretch()
        self._predictor.forget()

    def _follow_set_point(self, target: float, ebar: float, ybar: float, ubar: float,
                          moving: bool, y_d: float) -> float:
        """Step 6: the target moved on by the drift on a followed ramp (its period means fed
        to the lag fit); at the ramp's stop its lead taken back (the ramp's fit believed);
        while the set-point holds, the hold's fit."""
        p, timing = self.p, self._timing
        fit, ramp = timing.fit, self._ramp
        if moving:
            if p.ramp_gain:
                # the set-point's change over the next event at its latest rate (a ramp's:
                # its change per event; the last moving one's at its stop, for the take-back)
                ramp.set_step(self._rate * timing.m * self.dt_s)
            if p.ramp_drift and self.crossings:
                if p.ramp_lag_id:
                    fit.add(ybar, ubar)
                self._fit_moving = True
                return self._follow(target)
        if ramp.drift and p.ramp_takeback:
            if p.ramp_lag_id:
                timing.adopt_fitted_lag()
            target = self._take_back(target)
        ramp.forget()
        if p.hold_lag_id and not moving:
            if self._fit_moving:
                fit.restart()  # a hold's fit starts where the ramp's ended
            # u moves linearly within the period (``interpolate``), so its mean is the mean
            # of its ends: no per-sample sums on a holding set-point (its last end is the
            # ramp's end, a step later than the ramp's per-sample means take it)
            fit.add(ebar + y_d, 0.5 * (self._u_first + self.u))
            timing.adopt_fitted_lag()
        else:
            fit.restart()
        self._fit_moving = moving
        return target

    def _follow(self, target: float) -> float:
        """``ramp_drift``: the event's target, its universe and the bracket's ends moved on
        by the drift learnt so far; the drift then learns this event's whole move."""
        d = self._ramp.drift
        if d:
            self._move_bracket(d)
        out = self._clip(target + d)
        self._ramp.learn(out - self.u)
        return out

    def _take_back(self, target: float) -> float:
        """``ramp_takeback``: the set-point has stopped; u, its universe and the bracket's
        ends step back by the lead the ramp had built."""
        back = self._ramp.lead(self._timing.k)
        self._move_bracket(-back)
        return self._clip(target - back)

    def _move_bracket(self, d: float) -> None:
        """The universe and the bracket's ends (the last u either side) moved by ``d``."""
        self.universe_lo += d
        self.universe_hi += d
        self._u_side[1] += d
        self._u_side[-1] += d

    def _time_answer(self, target: float, y: float, y_d: float) -> None:
        """``answer_stretch``: an answer timed since the last event applied; the first move
        the actuator makes starts the watch of the plant's answer to it."""
        answer = self._answer
        if answer.due:
            answer.due = False
            self._answered()
        if answer.unmoved and self._clip(target) != self.u:
            # any change beyond rounding is an answer, so a noisy output answers at once
            # and is never stretched
            answer.start(y, abs(y_d))
            self._answer_watch = answer.watch

    def _answered(self) -> None:
        """The period doubled until it is longer than the answer time (an event no longer
        judges a move the plant has not yet answered), the dead time added to the lead."""
        timing, samples = self._timing, self._answer.samples
        timing.set_dead_time(samples)
        m = timing.m
        while timing.m <= samples and timing.can_stretch():
            self._stretch()
        # events longer for a dead time, not for a slow plant (the lag's stretch): the drift
        # keeps its time constant in seconds, so its weight per event grows with the period
        self._ramp.keep_seconds(timing.m, m)
        timing.raise_lead()
