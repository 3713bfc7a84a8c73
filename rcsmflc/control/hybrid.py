"""The hybrid PD + feedforward structure of Section 6.2.2 (eqs. 52-55), velocity form.

    F = (m + I_R) (dv_d/dt - Kp e - Kd edot) + I_R' v^2 + F_RC,      e = v - v_d

(the paper writes ``e = v_d - v``; this package keeps ``e = y - y_d`` everywhere, hence the
minus signs).  ``m`` and ``I_R`` come from the compiled robot model, never typed in twice;
``I_R' = dI_R/ds`` is zero for wheels of constant inertia.  The grade, rolling resistance,
an unknown payload and everything else are left to the adaptive term ``F_RC``, which is any
registered controller (by default the robust RC-SMFLC) or ``none``.  By eq. (55) the PD part
makes the error dynamics a stable first-order filter with pole ``-Kp`` and the adaptive term
compensates ``m g z'(s)``: it acts as accelerator or brake.
"""

from __future__ import annotations

from .base import Controller
from .baselines import Differentiator


class Hybrid:
    """Total longitudinal force from feedforward, PD and an adaptive term.

    Parameters
    ----------
    adaptive : Controller
        The adaptive term (output in N, limited to the plant's force range); ``none`` is the
        registered constant-zero controller.
    mass_kg, reflected_inertia_kg : float
        m and I_R of the robot model.
    kp : float
        Proportional gain on the speed error, 1/s.
    kd : float
        Derivative gain (on the filtered rate of the speed error), dimensionless.
    dt_s, u_min, u_max : float
        Sample period and force limits of the plant.
    derivative_filter_s : float
        Low-pass time constant of the error rate used by Kd, s.
    speed_filter_s : float
        First-order low-pass on the measured speed seen by the PD term, s (0 = none).  With
        sensor noise the P term would otherwise pass ``m Kp sigma_v`` of white force noise
        to the motors at every physics step (chattering); the filter's lag is far below the
        loop's ``1/Kp``.  The adaptive term sees the raw reading (it averages over events).
    """

    def __init__(self, adaptive: Controller, mass_kg: float, reflected_inertia_kg: float,
                 kp: float, kd: float, dt_s: float, u_min: float, u_max: float,
                 derivative_filter_s: float = 0.05, speed_filter_s: float = 0.0) -> None:
        self.adaptive = adaptive
        self._adaptive_update = adaptive.update  # bound once: called every physics step
        self.m_eff_kg = mass_kg + reflected_inertia_kg
        self.kp = kp
        self.kd = kd
        self.u_min = u_min
        self.u_max = u_max
        self._de = Differentiator(dt_s, derivative_filter_s)
        self._alpha_v = 1.0 if speed_filter_s <= 0 else dt_s / (speed_filter_s + dt_s)
        self._m_kp = self.m_eff_kg * kp
        self._v_f = float("nan")
        self.f_pd_n = self.f_n = 0.0
        self.f_rc_n = adaptive.u
        self.saturation = 0
        self.held_nonfinite = 0

    def update(self, v: float, v_d: float, a_d: float) -> float:
        """Total force for this step (N), within the limits.

        The PD and adaptive parts are kept in ``f_pd_n`` and ``f_rc_n`` for logging; the
        feedforward ``m_eff_kg * a_d`` is a function of time the runner derives itself.
        """
        if v - v != 0.0:
            # A non-finite speed reading never reaches the motors: hold the last force.
            self.held_nonfinite += 1
            return self.f_n
        v_f = self._v_f
        v_f = v if v_f != v_f else v_f + self._alpha_v * (v - v_f)
        self._v_f = v_f
        if self.kd:
            e = v_f - v_d
            f_pd = -self.m_eff_kg * (self.kp * e + self.kd * self._de(e))
        else:
            f_pd = self._m_kp * (v_d - v_f)
        # The feedforward (+ I_R' v^2, zero for constant wheel inertia) carries dv_d/dt, so
        # the adaptive term sees a fixed set-point, and the raw speed (it averages over its
        # own events).
        f_rc = self._adaptive_update(v, v_d, 0.0, self.saturation)
        self.f_pd_n = f_pd
        self.f_rc_n = f_rc
        f = self.m_eff_kg * a_d + f_pd + f_rc
        if f >= self.u_max:
            self.saturation = 1
            f = self.u_max
        elif f <= self.u_min:
            self.saturation = -1
            f = self.u_min
        else:
            self.saturation = 0
        self.f_n = f
        return f
