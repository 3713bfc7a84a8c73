"""The robust RC-SMFLC's view of the plant's timing: how long the plant takes to answer.

The paper does not say how long an iteration lasts (SPEC §1.2).  The robust law measures it:
the answer time of its first move (the dead time, ``answer_stretch``), the lag after each
crossing (events until sigma turns back: ``lag_refractory``, ``lag_lead``,
``stretch_events`` / ``max_stretches``) and the lag fitted on the period means
(``ramp_lag_id``, ``hold_lag_id``).  From them follow the event period (in samples) and the
lead of sigma (in events) that :class:`~rcsmflc.control.rc_sigma.SigmaPredictor` looks
ahead by.
"""

from __future__ import annotations

import math
from collections import deque

from .rc_params import MAX_EVENT_PERIOD_S, RCParams
from .rc_sigma import ROUNDING_REL

#: the measured lag forgets a long measurement by this factor per later crossing
LAG_DECAY = 0.9
#: excursions between crossings that shrink by less than this ratio are a limit cycle
CYCLE_RATIO = 0.5
#: on a moving set-point only excursions that do not shrink at all are: a search chasing a
#: ramp leaves a slowly decaying ripple, and longer events would track the ramp coarser
MOVING_CYCLE_RATIO = 1.0
#: the lead follows the shortest of this many last lag measurements
LAG_WINDOW = 5
#: events the law waits, after its first move, for the plant's answer (``answer_stretch``)
#: before it searches on without it (a move below a deadband, a stuck output); 0.64 s at
#: the shipped 40 ms, 4x the answer of the 10-sample dead time the welding family has
ANSWER_WAIT_EVENTS = 16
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


class AnswerTime:
    """When did the output first answer the law's first move (``answer_stretch``)?

    After the first move, every sample until y leaves where it was counts: the samples that
    takes are the plant's dead time plus one.  Any change beyond rounding is an answer, so a
    noisy output answers at once and is never stretched (under noise the time to a
    *significant* answer measures the signal-to-noise ratio, not the plant).  While the
    answer is awaited the law makes no second move, for at most ``ANSWER_WAIT_EVENTS``
    events.  Whether it is awaited is the law's (its per-sample path holds :meth:`watch`
    while it is).

    Parameters
    ----------
    on : bool
        ``answer_stretch``: time the first move at all.
    """

    def __init__(self, on: bool) -> None:
        self.unmoved = on  # the first move not yet made (and to be timed)
        self.due = False  # answered after more than one sample: to apply at the event
        self.samples = 0  # the answer time, samples (0: not timed)
        self._y_ref = self._thr = 0.0
        self._waited = self._waited_events = 0

    def start(self, y: float, y_d_abs: float) -> None:
        """The first move is made: the output ``y`` it starts from, rounding of ``|y_d|``."""
        self.unmoved = False
        self._y_ref, self._thr = y, ROUNDING_REL * y_d_abs

    def watch(self, y: float) -> bool:
        """One sample after the first move; True when y has left where it was (the answer)."""
        self._waited += 1
        if abs(y - self._y_ref) > self._thr:
            self.samples = self._waited
            self.due = self._waited > 1
            return True
        return False

    def keep_waiting(self) -> bool:
        """One event without the answer; False once ``ANSWER_WAIT_EVENTS`` have passed (no
        answer at all: the law searches on as before, nothing timed)."""
        self._waited_events += 1
        return self._waited_events <= ANSWER_WAIT_EVENTS


class PlantTiming:
    """How long is an event, and how far ahead (in events) must sigma look?

    The event period ``m`` (samples) starts at ``event_period_s`` and doubles
    (:meth:`stretch`) when the answer time exceeds it or the lags measured after crossings
    span ``stretch_events`` while the excursions do not decay.  The lead ``k`` (events) is at
    least ``lead_s`` (or the fitted lag, if longer) plus the dead time and half a period, and
    at least the shortest recent lag (``lag_lead``).  ``lag_events`` is the lag measured, the
    law's refractory period after a crossing (``lag_refractory``).

    Parameters
    ----------
    p : RCParams
        The law's parameters.
    dt_s : float
        Sample period, s.
    u_range : float
        The actuator's range ``u_max - u_min`` (the fit's scale of "u moved").
    """

    def __init__(self, p: RCParams, dt_s: float, u_range: float) -> None:
        self.p = p
        self.dt_s = dt_s
        self.u_range = u_range
        self.m = max(1, round(p.event_period_s / dt_s))  # samples per event
        self.dead_s = 0.0  # the dead time measured, s (added to the lead: answer_stretch)
        self.fit_lag_s = 0.0  # ramp_lag_id / hold_lag_id: the lag identified, s
        self.k0 = self.k = self.lead_events()
        self.lags: deque[int] = deque(maxlen=LAG_WINDOW)
        self.lag_events = 1.0
        self.stretches = 0
        self.fit = LagFit()

    def lead_events(self) -> float:
        """The lead of sigma in events, at least: ``lead_s`` (or the lag identified, if
        longer) and the dead time measured, plus half a period (the mean of a period is half a
        period old)."""
        period_s = self.m * self.dt_s
        lead_s = max(self.p.lead_s, self.fit_lag_s) + self.dead_s
        return (lead_s + 0.5 * period_s) / period_s

    def raise_lead(self) -> None:
        """The least lead recomputed (a dead time or a lag measured); the lead kept if longer."""
        self.k0 = self.lead_events()
        self.k = max(self.k0, self.k)

    def can_stretch(self) -> bool:
        """Whether the period may double within ``MAX_EVENT_PERIOD_S``."""
        return self.m * self.dt_s * 2 <= MAX_EVENT_PERIOD_S

    def stretch(self) -> None:
        """The event period doubles; the lead (in events), the lag measured and the fit
        follow (the law moves what else counts per event)."""
        self.m *= 2
        self.k0 = self.lead_events()
        self.k = max(self.k0, 0.5 * self.k)
        self.lags.clear()
        self.fit.restart()  # the fit is per event period
        self.lag_events = max(1.0, 0.5 * self.lag_events)
        self.stretches += 1

    def set_dead_time(self, answer_samples: int) -> None:
        """The dead time from the answer time (one sample of it is the sample itself)."""
        self.dead_s = (answer_samples - 1) * self.dt_s

    def measure_lag(self, since: int, peak_last: float, peak_same: float, moving: bool) -> bool:
        """Sigma turned back ``since`` events after a crossing: that is the plant's lag.  It
        sets the refractory period (``lag_events``) and the lead (``lag_lead``); True where
        the period should double (``stretch_events``): the median lag spans several events
        and the excursions (the last, ``peak_last``, against the last on its side,
        ``peak_same``) do not decay."""
        p = self.p
        # max() of two floats written out (the same value): a builtin call costs ~0.25 us
        decayed, lag = self.lag_events * LAG_DECAY, float(since)
        self.lag_events = lag if lag > decayed else decayed
        self.lags.append(since)
        if p.lag_lead:
            # the lead covers at least the shortest recent lag: a disturbance only lengthens
            # the apparent lag, the plant's own is the lower envelope
            shortest = float(min(self.lags))
            self.k = shortest if shortest > self.k0 else self.k0
        cycle_ratio = MOVING_CYCLE_RATIO if moving else CYCLE_RATIO
        # events too short for the plant: a limit cycle, or a dead time they do not cover
        return bool(p.stretch_events and len(self.lags) == self.lags.maxlen
                    and sorted(self.lags)[len(self.lags) // 2] >= p.stretch_events
                    and peak_last >= cycle_ratio * peak_same
                    and self.stretches < p.max_stretches
                    and self.can_stretch())

    def adopt_fitted_lag(self) -> None:
        """At a ramp's stop (``ramp_lag_id``) or at every event of a hold (``hold_lag_id``):
        if the fit's lag is more than ``LAG_ID_RATIO`` times the lead of sigma beyond the
        dead time measured, the lead becomes it plus the dead time, at most ``LAG_ID_CAP``
        times what it was (for the take-back and the hold after it, and what follows)."""
        period_s = self.m * self.dt_s
        # the fit is a lag: compared with, and added to, the lead beyond the dead time
        # measured (on the 0.99 pole behind 10 samples: fit 1.17 s, lead 0.48 s of which
        # 0.1 s is the dead time); a lag the comparison would not take is not checked further
        lag_lead_s = self.k * period_s - self.dead_s
        lag_s = self.fit.lag_s(period_s, self.u_range, LAG_ID_RATIO * lag_lead_s)
        if lag_s is not None:
            lag_s = min(lag_s, LAG_ID_CAP * lag_lead_s)
            self.fit_lag_s = min(lag_s, MAX_EVENT_PERIOD_S)  # lead_s's bound
            self.raise_lead()


class LagFit:
    """The plant's lag fitted on event-period means (``ramp_lag_id``, ``hold_lag_id``): the
    least squares of ``ybar_{j+1} = a ybar_j + b ubar_j + c``, from running sums, and the lag
    ``-T / ln a`` of a first-order plant with that pole."""

    def __init__(self) -> None:
        self.restart()

    def restart(self) -> None:
        """The sums emptied (a new ramp or hold, a new event period)."""
        self._s = (0.0,) * 10  # n, then the sums of y_j, u_j, y_{j+1} and their products
        self._prev = (math.nan, math.nan)

    def add(self, ybar: float, ubar: float) -> None:
        """One event's means of y and u (the pair they follow is the regression's row)."""
        yp, up = self._prev
        self._prev = (ybar, ubar)
        if yp != yp:
            return
        # one tuple built, not ten list items updated: a third cheaper, the same sums
        n, sy, su, sy1, syy, suu, syu, syy1, suy1, sy1y1 = self._s
        self._s = (n + 1.0, sy + yp, su + up, sy1 + ybar, syy + yp * yp, suu + up * up,
                   syu + yp * up, syy1 + yp * ybar, suy1 + up * ybar, sy1y1 + ybar * ybar)

    def lag_s(self, period_s: float, u_range: float,
              beyond_s: float = -math.inf) -> float | None:
        """The fitted lag, s, or ``None`` where the fit is not believed: fewer than
        ``LAG_ID_MIN_EVENTS`` rows, u or y not moved beyond rounding, no excitation beyond
        a common trend, no pole in (0, 1), u not raising y (eq. 46's ``b_hat > 0``) or
        explaining less than ``LAG_ID_SHARE`` of y's motion.  At most the span fitted.

        ``beyond_s``: the lag is wanted only where, with half a period (the means' age), it
        is longer than this; shorter, ``None`` at once, without the fit's last checks (a
        hold asks at every event, and its lag is mostly the lead's, not beyond it)."""
        n, sy, su, sy1, syy, suu, syu, syy1, suy1, sy1y1 = self._s
        if n < LAG_ID_MIN_EVENTS:
            return None
        # centred normal equations of (a, b); the checks below in the order that leaves
        # the lag's own (``beyond_s``) to the pole, the others after it: any that fails is
        # None, so the order changes nothing but the work done
        cyy, cuu, cyu = syy - sy * sy / n, suu - su * su / n, syu - sy * su / n
        cyy1, cuy1 = syy1 - sy * sy1 / n, suy1 - su * sy1 / n
        det = cyy * cuu - cyu * cyu
        # no excitation beyond the ramp itself (det > 0: implied where the variances pass
        # the "moved" check below, needed here to divide by it before that check)
        if not (det > 1e-12 * cyy * cuu and det > 0.0):
            return None
        a = (cyy1 * cuu - cuy1 * cyu) / det
        if not 0.0 < a < 1.0:
            return None
        # a lag longer than the span it was fitted on is not resolved by it (min() written
        # out: a builtin call costs ~0.25 us on CPython 3.11, and this runs at every event)
        lag, span_s = -period_s / math.log(a), n * period_s
        if span_s < lag:
            lag = span_s
        if not lag + 0.5 * period_s > beyond_s:
            return None
        if not (cuu > n * (LAG_ID_MOVED_REL * u_range) ** 2
                and cyy > n * (LAG_ID_MOVED_REL * sy / n) ** 2):
            return None  # nothing moved beyond what the sums' rounding leaves: no data
        b = (cuy1 * cyy - cyy1 * cyu) / det
        c11 = sy1y1 - sy1 * sy1 / n
        sse, sse_without_u = c11 - a * cyy1 - b * cuy1, c11 - cyy1 * cyy1 / cyy
        if not (b > 0 and sse <= (1.0 - LAG_ID_SHARE) * sse_without_u):
            return None  # y does not follow u as a lag: not the plant's answer to the law
        return lag
