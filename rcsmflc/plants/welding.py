"""The arc-welding cooling-rate plant of Section 6.1 (linearised thermal model).

``Gm(z) = 0.11 (z + 1)^2 / ((z - 0.96)(z - 0.63))``, i.e. the difference equation

    y_k = 1.59 y_{k-1} - 0.6048 y_{k-2} + 0.11 (u_k + 2 u_{k-1} + u_{k-2})

with DC gain ``0.11 * 4 / (0.04 * 0.37) = 29.73``: the general discrete plant of
:mod:`rcsmflc.plants.lti` with these coefficients.  The input is the torch's thermal power,
the output the centreline cooling rate.  The paper gives no units; the scenarios state
theirs (kW in, K/s out).  The controller never sees the coefficients.
"""

from __future__ import annotations

from .lti import LTIPlant

#: numerator and denominator of Gm(z), in powers of z^-1
NUM = (0.11, 0.22, 0.11)
DEN = (1.0, -(0.96 + 0.63), 0.96 * 0.63)
DC_GAIN = sum(NUM) / sum(DEN)


class WeldingPlant(LTIPlant):
    """The :class:`~rcsmflc.plants.lti.LTIPlant` of ``Gm(z)``: the paper's coefficients.

    Parameters
    ----------
    sample_period_s : float
        Time per sample (the paper's model is per sample; this sets the time axis), s.
    u_min, u_max : float
        Torch power limits, kW.
    y0 : float
        Initial output, K/s; the plant starts at the equilibrium for ``y0``.
    noise_std : float
        Gaussian measurement noise on y (seeded), K/s.
    """

    def __init__(self, sample_period_s: float, u_min: float, u_max: float, y0: float = 0.0,
                 noise_std: float = 0.0) -> None:
        super().__init__(NUM, DEN, sample_period_s, u_min, u_max, y0, noise_std)
