"""The arc-welding cooling-rate plant of Section 6.1 (linearised thermal model).

``Gm(z) = 0.11 (z + 1)^2 / ((z - 0.96)(z - 0.63))``, i.e. the difference equation

    y_k = 1.59 y_{k-1} - 0.6048 y_{k-2} + 0.11 (u_k + 2 u_{k-1} + u_{k-2})

with DC gain ``0.11 * 4 / (0.04 * 0.37) = 29.73``.  The input is the torch's thermal power,
the output the centreline cooling rate.  The paper gives no units; the scenarios state
theirs (kW in, K/s out).  The controller never sees the coefficients.
"""

from __future__ import annotations

import math

import numpy as np

from .plant import Observation, PlantFault

#: numerator and denominator of Gm(z), in powers of z^-1
NUM = (0.11, 0.22, 0.11)
DEN = (1.0, -(0.96 + 0.63), 0.96 * 0.63)
DC_GAIN = sum(NUM) / sum(DEN)


class WeldingPlant:
    """Discrete plant ``Gm(z)`` behind the :class:`~rcsmflc.plant.Plant` interface.

    Parameters
    ----------
    sample_period_s : float
        Time per sample (the paper's model is per sample; this sets the time axis).
    u_min, u_max : float
        Torch power limits, kW.
    y0 : float
        Initial output; the plant starts at the equilibrium for ``y0``.
    noise_std : float
        Gaussian measurement noise on y (seeded), output units.
    """

    discrete = True

    def __init__(self, sample_period_s: float, u_min: float, u_max: float, y0: float = 0.0,
                 noise_std: float = 0.0) -> None:
        self.dt_s = sample_period_s
        self.u_min = u_min
        self.u_max = u_max
        self.y0 = y0
        self.noise_std = noise_std
        self.saturation = 0
        self.reset(0)

    def reset(self, seed: int) -> Observation:
        self._rng = np.random.default_rng(seed)
        u_eq = self.y0 / DC_GAIN
        self._y = [self.y0, self.y0]
        self._u = [u_eq, u_eq]
        self.k = 0
        return Observation(self.y0, self.y0)

    def step(self, u: float) -> Observation:
        if not math.isfinite(u):
            raise PlantFault(f"step {self.k}: non-finite input u={u} refused")
        self.saturation = 1 if u >= self.u_max else (-1 if u <= self.u_min else 0)
        u = min(max(u, self.u_min), self.u_max)
        y1, y2 = self._y
        u1, u2 = self._u
        y = -DEN[1] * y1 - DEN[2] * y2 + NUM[0] * u + NUM[1] * u1 + NUM[2] * u2
        self._y = [y, y1]
        self._u = [u, u1]
        self.k += 1
        ym = y + self._rng.normal(0.0, self.noise_std) if self.noise_std > 0 else y
        return Observation(ym, y)
