"""The robust RC-SMFLC on a moving set-point: the drift of u a ramp asks for, and its take-back.

A ramp in y_d asks for a ramp in u, which a search for one fixed u* (the paper's bisection)
can only chase (SPEC §1.2).  Parameters ``ramp_drift``, ``ramp_gain`` and ``ramp_takeback``;
where the law applies them (after the first crossing, while the set-point moves) is the law's.
"""

from __future__ import annotations

import math

#: events lengthened to cover a dead time (``answer_stretch``) raise ramp_drift's weight per
#: event with them, so the drift's time constant in seconds is kept (False: kept per event)
DRIFT_KEEPS_SECONDS = True


class SetpointDrift:
    """By how much must u move on per event, beyond the search, to follow a moving set-point?

    ``drift`` is the exponential mean of the law's own moves per event (``ramp_drift`` the
    weight of the newest): the search then works on what is left.  When the set-point
    stops, the lead its ramp had built behind a lag H (u ahead of the holding input by
    H du/dt) is :meth:`lead` ``(k)``, the drift per event times the lead of sigma in events.

    With ``ramp_gain`` the mean is of the moves *per unit of the set-point's change* (a gain,
    du/dy_d: the plant's inverse DC gain), and the drift of an event is that gain times the
    set-point's change over the last event (:meth:`set_step`): a ramp's constant change
    gives the same drift as the mean of the moves, a curve's changing one a drift that
    follows it at once instead of a mean that lags its growing (or turning) slope.  The gain
    is learnt by normalised least mean squares, normalised by the larger of this change's
    square and the mean of the past ones, so a crest (the change through 0) neither divides
    by 0 nor learns from noise.

    Parameters
    ----------
    ramp_drift : float
        Weight of the newest move in the drift (0: off).
    ramp_gain : bool
        Learn the drift per unit of set-point change, not per event.
    """

    def __init__(self, ramp_drift: float, ramp_gain: bool = False) -> None:
        self.ramp_drift = ramp_drift
        self.ramp_gain = ramp_gain
        self.drift = 0.0  # u's move per event the ramp asks for
        self.weight = ramp_drift  # the newest move's weight per event
        self.gain = 0.0  # ramp_gain: u's move per unit of y_d's change
        self._step = 0.0  # ramp_gain: y_d's change over the last event
        self._scale2 = 0.0  # ramp_gain: the mean square of those changes

    def set_step(self, dyd: float) -> None:
        """``ramp_gain``: y_d changed by ``dyd`` over the last event; the drift is the gain
        times it."""
        if self.ramp_gain:
            drift = self.gain * dyd
            if not abs(drift) < math.inf:  # a change (or a drift) that overflows: none
                dyd = drift = 0.0
            self._step = dyd
            self.drift = drift

    def learn(self, move: float) -> None:
        """The drift learns this event's whole ``move`` of u (the drift's share included)."""
        if not self.ramp_gain:
            self.drift = self.drift + self.weight * (move - self.drift)
            return
        dyd = self._step
        sq = dyd * dyd
        if not 0.0 < sq < math.inf:  # no change (or one that under- or overflows)
            return
        self._scale2 += self.weight * (sq - self._scale2)
        # NLMS: on a constant change exactly the per-event mean above, scaled by it
        self.gain += self.weight * (move - self.gain * dyd) * dyd / max(sq, self._scale2)
        self.drift = self.gain * dyd

    def forget(self) -> None:
        """The set-point holds: the drift forgotten.  Its gain is the plant's, and is kept
        for the next ramp (with the changes' mean square, so a set-point that moves by a
        rounding error learns nothing from it)."""
        self.drift = 0.0

    def lead(self, lead_events: float) -> float:
        """The lead a ramp has built, behind a lag of ``lead_events`` events: ``ramp_takeback``
        steps u back by it when the set-point stops."""
        return lead_events * self.drift

    def stretch(self) -> None:
        """The event period doubled: a move per event, so twice it keeps the rate of u."""
        self.drift *= 2.0

    def keep_seconds(self, m_new: int, m_old: int) -> None:
        """Events lengthened from ``m_old`` to ``m_new`` samples for a dead time: the drift
        keeps its time constant in seconds, so its weight per event grows with the period
        (not for a slow plant: the lag's stretch leaves it)."""
        if DRIFT_KEEPS_SECONDS:
            self.weight = min(1.0, self.ramp_drift * m_new / m_old)
