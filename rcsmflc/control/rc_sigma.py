"""The robust RC-SMFLC's sliding variable: the error the present u is predicted to settle to.

``sigma = ebar + k (ebar - ebar_prev)`` is the paper's diagonal ``e + H edot`` (eq. 43's
surface turned into a prediction) on the event periods' mean errors, with ``k`` the lead of
sigma in events (``lead_s`` plus half a period, the mean's age, over the period; set by
:class:`~rcsmflc.control.rc_timing.PlantTiming`).  Parameters ``noise_sigmas`` and
``rate_span_frac``.
"""

from __future__ import annotations

import math
from collections import deque

#: a predicted error below this fraction of |y_d| is rounding, not information: a plant
#: started at rest on its set-point reads 1e-14 off it, and a move then kicked it
ROUNDING_REL = 1e-12
#: ``rate_span_frac``: the longest span the rate is read over, events
RATE_SPAN_MAX_EVENTS = 16


class SigmaPredictor:
    """Where will the present u leave the output, and is that measurably off the set-point?

    Per event, from the period's mean error ``ebar`` and its standard error ``sem``, the
    prediction ``sigma`` and its side: +1 / -1 beyond ``noise_sigmas`` standard errors of
    sigma (and beyond rounding), 0 where it says nothing (no move).  Behind a long lead the
    one-event rate's noise hides a clear standing error, so an inconclusive sigma is read
    again with the rate over a span of the lead (``rate_span_frac``).

    Parameters
    ----------
    noise_sigmas : float
        Standard errors sigma must exceed to count.
    rate_span_frac : float
        Span of the lead, as a fraction of its events, the rate is read again over (0 off).
    """

    def __init__(self, noise_sigmas: float, rate_span_frac: float) -> None:
        self.noise_sigmas = noise_sigmas
        self.rate_span_frac = rate_span_frac
        self._ebar_prev = math.nan
        self._sem_prev = 0.0
        # rate_span_frac: the last events' (ebar, sem)
        self._hist: deque[tuple[float, float]] = deque(maxlen=RATE_SPAN_MAX_EVENTS)

    def forget(self) -> None:
        """The span's history emptied: the event period changed (its means are another
        period's)."""
        self._hist.clear()

    def predict(self, ebar: float, sem: float, lead_events: float,
                y_d_abs: float) -> tuple[float, int]:
        """Sigma of this event and its side, ``lead_events`` ahead; the first event, with no
        rate yet, predicts ``ebar`` itself."""
        prev, self._ebar_prev = self._ebar_prev, ebar
        sem_prev, self._sem_prev = self._sem_prev, sem
        if prev != prev:  # first event: no rate yet
            sigma, side = ebar, self.judge(ebar, sem, y_d_abs)
        else:
            sigma, side = self.over_span(ebar, sem, prev, sem_prev, 1, lead_events, y_d_abs)
        # rate_span_frac: a rate lost in noise is read again over a span of the lead
        hist = self._hist
        if not side:
            span = int(lead_events * self.rate_span_frac)
            if len(hist) < span:  # min() written out: a builtin call costs ~0.25 us
                span = len(hist)
            if span > 1:
                e_then, sem_then = hist[-span]
                sig_span, side = self.over_span(ebar, sem, e_then, sem_then, span,
                                                lead_events, y_d_abs)
                if side:
                    sigma = sig_span
        hist.append((ebar, sem))
        return sigma, side

    def over_span(self, ebar: float, sem: float, e_then: float, sem_then: float, span: int,
                  lead_events: float, y_d_abs: float) -> tuple[float, int]:
        """Sigma from the rate over the last ``span`` events (``ebar`` then ``e_then``), and
        its side, judged on its standard error (both means' errors propagated)."""
        k = lead_events / span
        sigma = ebar + k * (ebar - e_then)
        # :meth:`judge`, written out: this runs at every event (and its max() as a
        # conditional expression, the same value: a builtin call costs ~0.25 us)
        thr = self.noise_sigmas * math.hypot((1.0 + k) * sem, k * sem_then)
        rounding = ROUNDING_REL * y_d_abs
        if rounding > thr:
            thr = rounding
        return sigma, 1 if sigma > thr else (-1 if sigma < -thr else 0)

    def judge(self, sigma: float, sem_s: float, y_d_abs: float) -> int:
        """+1 / -1 where sigma is beyond ``noise_sigmas`` standard errors ``sem_s`` (and beyond
        rounding of ``|y_d|``), 0 where it says nothing."""
        thr = max(self.noise_sigmas * sem_s, ROUNDING_REL * y_d_abs)
        return 1 if sigma > thr else (-1 if sigma < -thr else 0)
