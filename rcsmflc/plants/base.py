"""The one interface every plant implements.

A plant is advanced one *sample* at a time: the runner reads the measurement, asks the
controller for an input and calls :meth:`Plant.step`.  For the discrete welding model a
sample is one step of the difference equation; for the MuJoCo rover it is one physics step.

Sign convention used everywhere in this package: the error is ``e = y - y_d`` (the paper's
Section 4 convention), so ``e < 0`` means the output is below its set-point.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol


class PlantFault(RuntimeError):
    """The plant's state became invalid (NaN, divergence, robot flipped).

    The runner stops the run with exit status 1 and prints this message, which names the
    step, the time and the cause.
    """


@dataclass(slots=True)
class Observation:
    """What the plant reports after a step.

    Attributes
    ----------
    y : float
        The measured output the controller sees (noise included), e.g. speed in m/s.
    y_true : float
        The same output without measurement noise (for metrics and logging).
    position_m : float
        Path coordinate (rover) or 0 for plants without one; phases of rover scenarios are
        entered by position.
    """

    y: float
    y_true: float
    position_m: float = 0.0


class Plant(Protocol):
    """A plant driven by one scalar input per sample."""

    #: sample period of the plant, s
    dt_s: float
    #: input limits in the plant's input units (N for the rover, kW for the welding torch)
    u_min: float
    u_max: float

    def reset(self, seed: int) -> Observation:
        """Return the plant to its initial state; ``seed`` drives any noise."""

    def step(self, u: float) -> Observation:
        """Apply input ``u`` (clipped to the limits by the plant) for one sample.

        The returned Observation may be the plant's own, updated in place by the next
        step (the rover's is: it saves an allocation per physics step); read its fields,
        do not keep the object.
        """


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised as a KeyboardInterrupt (by the CLI's handler): every cleanup of an
    interrupted run (the runner keeping the samples so far, the removal of an unfinished
    recording file) runs for it as it does for Ctrl-C."""
