"""The heading loop: a second, decentralised SISO loop that holds the robot on its line.

The paper ends (Section 7) by proposing RC-SMFLC for multivariable plants through a
decentralised strategy, one SISO loop per output.  The speed loop (:mod:`rcsmflc.control.hybrid`)
drives the sum of the wheel torques; this loop drives their difference between the right
and the left side, and neither sees the other's output.

Path and guidance
    The path is the straight line the robot starts on, the x axis (y = 0, heading 0).
    Pure pursuit aims at the point ``lookahead_m`` ahead on the path: the heading wanted is
    ``psi_d = -atan(y / L)`` and the yaw rate that turns onto it on an arc is
    ``r_d = 2 v sin(psi_d - psi) / L``.  Linearised, the lateral offset obeys
    ``y'' + (2 v / L) y' + (2 v^2 / L^2) y = 0``: a damping of 1/sqrt(2) at every speed, a
    natural frequency ``sqrt(2) v / L``.  Only geometry and the measured speed: no model.
Rate loop
    The hybrid structure of the speed loop (eqs. 52-55) on the yaw rate ``r`` against
    ``r_d``: ``D = J (-Kp (r - r_d)) + D_a`` with ``J = I_zz r_w / (N w)`` the yaw inertia
    referred to one wheel's torque (I_zz of the whole robot about its vertical axis, r_w the
    wheel radius, N the driven wheels, w their mean half track, all from the compiled model)
    and ``D_a`` the adaptive term: any registered controller, the robust RC-SMFLC by default.
    It finds what the PD part cannot know: the tyres' scrub that resists a skid-steer turn, a
    caster's drag, a side slope's yaw moment.  ``D`` (N m) is added to the right wheels'
    torque and taken from the left ones', so ``D > 0`` turns left (yaw up).

The loop acts every ``sample_period_s`` (a multiple of the physics step): the heading moves
a hundred times slower than the wheel torques, and the speed loop keeps the physics step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..config import require
from .base import Controller
from .hybrid import Hybrid

#: yaw-rate P gain of the rate loop, 1/s (as the speed loop's Kp = 10/s, it is a bandwidth)
DEFAULT_KP_PER_S = 40.0


@dataclass
class HeadingParams:
    """The heading loop's own parameters (its adaptive term has its own).

    Parameters
    ----------
    controller : str
        The adaptive term of the rate loop: a registered controller, or ``"none"`` for no
        heading loop at all (equal torques on every wheel, as the speed loop alone gives).
    lookahead_m : float
        Pure pursuit's look-ahead distance, m.
    kp : float
        P gain of the yaw-rate loop, 1/s.
    max_torque_frac : float
        Share of each wheel motor's torque limit the heading loop may use, in (0, 1].
    sample_period_s : float
        How often the loop acts, s (rounded to a whole number of physics steps).
    """

    controller: str = "rcsmflc"
    lookahead_m: float = 3.0
    kp: float = DEFAULT_KP_PER_S
    max_torque_frac: float = 0.5
    sample_period_s: float = 0.01

    def validate(self) -> None:
        require(0.05 <= self.lookahead_m <= 100.0, "lookahead_m",
                f"must be in [0.05, 100] m, got {self.lookahead_m}")
        require(0 < self.kp <= 1000.0, "kp", f"must be in (0, 1000] 1/s, got {self.kp}")
        require(0 < self.max_torque_frac <= 1.0, "max_torque_frac",
                f"must be in (0, 1], got {self.max_torque_frac}")
        require(0 < self.sample_period_s <= 0.1, "sample_period_s",
                f"must be in (0, 0.1] s, got {self.sample_period_s}")


class HeadingLoop:
    """Pure-pursuit guidance + the hybrid rate loop; output the torque difference D (N m).

    Parameters
    ----------
    params : HeadingParams
    adaptive : Controller
        The rate loop's adaptive term, its limits ``-/+ max_torque_nm``.
    yaw_inertia_nm_s2 : float
        ``J`` of the module docstring, N m per rad/s^2.
    max_torque_nm : float
        The largest ``|D|``.
    dt_s : float
        The loop's sample period, s.
    """

    def __init__(self, params: HeadingParams, adaptive: Controller, yaw_inertia_nm_s2: float,
                 max_torque_nm: float, dt_s: float) -> None:
        self.p = params
        self.adaptive = adaptive
        self.rate = Hybrid(adaptive, yaw_inertia_nm_s2, 0.0, params.kp, 0.0, dt_s,
                           -max_torque_nm, max_torque_nm)
        self.inv_lookahead = 1.0 / params.lookahead_m
        self.r_d = 0.0

    def update(self, y_m: float, heading_rad: float, yaw_rate_rad_s: float,
               speed_mps: float) -> float:
        """The torque difference for this sample, N m (+: right wheels more, turning left)."""
        inv_l = self.inv_lookahead
        psi_d = -math.atan(y_m * inv_l)
        # reversing is not steered: at v <= 0 the wanted rate is 0
        v = speed_mps if speed_mps > 0.0 else 0.0
        self.r_d = r_d = 2.0 * v * math.sin(psi_d - heading_rad) * inv_l
        return self.rate.update(yaw_rate_rad_s, r_d, 0.0)
