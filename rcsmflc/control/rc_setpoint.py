"""The robust RC-SMFLC on a moving set-point: the drift of u a ramp asks for, and its take-back.

A ramp in y_d asks for a ramp in u, which a search for one fixed u* (the paper's bisection)
can only chase (SPEC §1.2).  Parameters ``ramp_drift`` and ``ramp_takeback``; where the law
applies them (after the first crossing, while the set-point moves) is the law's.
"""

from __future__ import annotations

#: events lengthened to cover a dead time (``answer_stretch``) raise ramp_drift's weight per
#: event with them, so the drift's time constant in seconds is kept (False: kept per event)
DRIFT_KEEPS_SECONDS = True


class SetpointDrift:
    """By how much must u move on per event, beyond the search, to follow a moving set-point?

    ``drift`` is the exponential mean of the law's own moves per event (``ramp_drift`` the
    weight of the newest): the search then works on what is left.  When the set-point
    stops, the lead its ramp had built behind a lag H (u ahead of the holding input by
    H du/dt) is :meth:`lead` ``(k)``, the drift per event times the lead of sigma in events.

    Parameters
    ----------
    ramp_drift : float
        Weight of the newest move in the drift (0: off).
    """

    def __init__(self, ramp_drift: float) -> None:
        self.ramp_drift = ramp_drift
        self.drift = 0.0  # u's move per event the ramp asks for
        self.weight = ramp_drift  # the newest move's weight per event

    def learn(self, move: float) -> None:
        """The drift learns this event's whole ``move`` of u (the drift's share included)."""
        self.drift = self.drift + self.weight * (move - self.drift)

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
