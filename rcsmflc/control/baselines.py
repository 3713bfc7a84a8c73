"""The baselines the paper builds on (Sections 2, 3 and 5.2) plus a PID, one interface.

All laws use ``e = y - y_d`` and a model of the plant as ``y^(n) = f(y, ydot) + b u`` with
estimates ``f_hat = -f_a0 y - f_a1 ydot`` and ``b_hat`` taken from the scenario (eq. 1);
``order`` is n (2 for the welding cooling rate, 1 for a velocity loop).

* ``pid``          : PID on -e with conditional-integration anti-windup.
* ``smc``          : eq. (6) / (20), switching term ``K sign(s)``.
* ``smc-bl``       : eq. (10) / (20), ``K sat(s / phi)`` with phi from eq. (13) (accuracy) or
  eq. (14) (balanced condition).
* ``diagonal-flc`` : eq. (28), two inputs e and edot, the diagonal rule base of Section 3.1.
* ``smflc``        : eqs. (29)-(30), one input s; by default the nonlinear transfer
  characteristic of Section 3.8.2 (gains growing with |s|, eq. 38), optionally the linear
  one, which is SMC-BL.
* ``ilc``          : eqs. (47) and (48) over repeated trials of a scenario, each input
  learning from the first output it moves.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Literal

from ..config import require, show
from .base import Controller
from .fuzzy import MAX_SUBSETS, infer_grid, infer_table, membership_degrees


class Differentiator:
    """Backward difference with an optional first-order low-pass (time constant ``tau_s``)."""

    def __init__(self, dt_s: float, tau_s: float = 0.0) -> None:
        self.dt_s = dt_s
        self.alpha = 1.0 if tau_s <= 0 else dt_s / (tau_s + dt_s)
        self.reset()

    def reset(self) -> None:
        self.prev = math.nan
        self.value = 0.0

    def __call__(self, x: float) -> float:
        if self.prev == self.prev:
            self.value += self.alpha * ((x - self.prev) / self.dt_s - self.value)
        self.prev = x
        return self.value


# -- PID --------------------------------------------------------------------------------------
@dataclass
class PIDParams:
    """PID gains in plant-input units per output unit (``kp``), per unit·s (``ki``), per
    unit/s (``kd``); ``u_bias`` is added to the output; ``derivative_filter_s`` filters D.

    ``u_bias`` left at ``None`` (default) is the input that holds the plant at rest where it
    starts (the controller's ``u_initial``, clipped to the limits: a bumpless start; 0 for
    the rover's adaptive term, whose feedforward carries the rest).

    ``tuning`` says where the gains come from: ``"manual"`` (``kp``, ``ki``, ``kd`` as given)
    or ``"critical-damping"`` (the rover only: the PI as the hybrid law's adaptive term with
    the gains of :meth:`critically_damped`, computed at run time from the robot's own m_eff
    and the scenario's ``hybrid.kp``; giving ``kp``, ``ki`` or ``kd`` as well is an error).
    A rover scenario that gives neither gains nor ``tuning`` gets ``"critical-damping"``; on
    the other plants the defaults below are placeholders, warned of when no gain is given
    (:func:`rcsmflc.runs.laws.pid_defaults`).
    """

    kp: float = 0.05
    ki: float = 0.1
    kd: float = 0.0
    u_bias: float | None = None
    derivative_filter_s: float = 0.0
    tuning: Literal["manual", "critical-damping"] = "manual"

    def validate(self) -> None:
        require(self.derivative_filter_s >= 0, "derivative_filter_s", "must be >= 0")

    def critically_damped(self, m_eff_kg: float, hybrid_kp_per_s: float,
                          hybrid_kd: float = 0.0) -> PIDParams:
        """These parameters with the gains that critically damp the hybrid's error dynamics.

        With ``F = m_eff (dv_d/dt - Kp e - Kd edot) + F_a`` on ``m_eff dv/dt = F - d`` and the
        adaptive term ``F_a = -ki ∫e`` (``kp = kd = 0``: the hybrid's PD already gives the
        proportional and derivative action), a constant disturbance ``d`` leaves the error
        dynamics ``(1 + Kd) s^2 + Kp s + ki / m_eff``, critically damped (a double pole at
        ``-Kp / (2 (1 + Kd))``) for ``ki = m_eff Kp^2 / (4 (1 + Kd))``: 1075 N/(m/s·s) for the
        43 kg rover at Kp = 10/s, Kd = 0.

        Parameters
        ----------
        m_eff_kg : float
            The robot's nominal mass plus the wheels' reflected inertia, kg (a payload unknown
            to the laws is not in it).
        hybrid_kp_per_s, hybrid_kd : float
            The hybrid law's Kp (1/s) and Kd (dimensionless).
        """
        ki = m_eff_kg * hybrid_kp_per_s ** 2 / (4.0 * (1.0 + hybrid_kd))
        return replace(self, kp=0.0, ki=ki, kd=0.0, tuning="manual")


class PID(Controller):
    """``u = u_bias - (kp e + ki ∫e + kd edot)``; the integral is frozen while the output is
    saturated in the direction the integral pushes (anti-windup).

    Attributes
    ----------
    u_bias : float
        The bias in use: ``u_bias`` of the parameters, or for ``None`` ``u_initial`` clipped
        to the limits.
    """

    name = "pid"
    Params = PIDParams

    def reset(self) -> None:
        # Only the rover's hybrid law knows m_eff and Kp; it hands over resolved gains.
        require(self.p.tuning == "manual", "controller.pid.tuning",
                f"= {self.p.tuning!r} needs the rover's hybrid law (m_eff and hybrid.kp); "
                "on this plant use 'manual' with kp, ki and kd")
        self._reset_common(self.p.u_bias)
        # the default starts inside the limits like any law's output; a bias the user sets
        # is the law's constant term and is used as given
        self.u_bias = self.u if self.p.u_bias is None else self.p.u_bias
        self.integral = 0.0
        self._d = Differentiator(self.dt_s, self.p.derivative_filter_s)

    def _update(self, y, y_d, yd_rate, saturation):
        p = self.p
        e = y - y_d
        edot = self._d(e)
        # -ki*e pushes u up when e < 0: skip integrating while that push is into a rail.
        push = -e
        if not ((saturation > 0 and push > 0) or (saturation < 0 and push < 0)):
            self.integral += e * self.dt_s
        u = self.u_bias - (p.kp * e + p.ki * self.integral + p.kd * edot)
        if u > self.u_max or u < self.u_min:
            # Back off the integral so the unclipped output sits on the limit.
            lim = self.u_max if u > self.u_max else self.u_min
            if p.ki != 0:
                self.integral += (u - lim) / p.ki
            u = lim
        return u


# -- sliding-mode family ------------------------------------------------------------------------
@dataclass
class SMCParams:
    """Parameters of the sliding-mode family (SMC, SMC-BL, diagonal FLC, SMFLC).

    Attributes
    ----------
    order : {1, 2}
        System order n; ``s = e`` (n = 1) or ``s = edot + lam e`` (n = 2), eq. (2)/(19).
    lam : float
        Sliding-surface bandwidth lambda, 1/s.
    k_gain : float
        Switching gain K (eq. 9), in units of y^(n) (output units / s^n).
    g_gain : float
        Gain G of eq. (6).
    b_hat, f_a0, f_a1 : float
        Model estimates ``b_hat`` and ``f_hat = -f_a0 y - f_a1 ydot``.
    phi_rule : {"balanced", "accuracy"}
        Boundary-layer width by eq. (14) ``phi = G K / lam`` or eq. (13) ``phi = eps lam^(n-1)``.
    epsilon : float
        Tracking accuracy for eq. (13), output units.
    derivative_filter_s : float
        Low-pass time constant on the measured derivatives.
    n_subsets : int
        Fuzzy subsets per input (diagonal FLC, SMFLC).
    e_max, edot_max : float
        Input ranges of the diagonal FLC (eq. 26); SMFLC normalises s by phi instead.
    """

    order: Literal[1, 2] = 2
    lam: float = 2.0
    k_gain: float = 100.0
    g_gain: float = 1.0
    b_hat: float = 1.0
    f_a0: float = 0.0
    f_a1: float = 0.0
    phi_rule: Literal["balanced", "accuracy"] = "balanced"
    epsilon: float = 1.0
    derivative_filter_s: float = 0.0
    n_subsets: int = 7
    e_max: float = 10.0
    edot_max: float = 50.0

    def validate(self) -> None:
        require(self.lam > 0, "lam", f"must be > 0, got {self.lam}")
        require(self.k_gain >= 0, "k_gain", "must be >= 0")
        require(self.b_hat != 0, "b_hat", "must be non-zero")
        require(self.epsilon > 0, "epsilon", "must be > 0")
        require(2 <= self.n_subsets <= MAX_SUBSETS, "n_subsets",
                f"must be in [2, {MAX_SUBSETS}], got {show(self.n_subsets)}")
        require(self.e_max > 0, "e_max", "must be > 0")
        require(self.edot_max > 0, "edot_max", "must be > 0")
        require(self.derivative_filter_s >= 0, "derivative_filter_s", "must be >= 0")
        # SMC-BL and SMFLC divide s by phi: K = 0 or G = 0 (or an underflow) made it 0
        require(self.phi > 0, "k_gain" if self.phi_rule == "balanced" else "epsilon",
                f"gives a boundary layer phi = {show(self.phi)}; it must be > 0 (phi_rule = "
                f"{self.phi_rule!r}: " + ("G K / lam)" if self.phi_rule == "balanced"
                                          else "epsilon lam^(order-1))"))

    @property
    def phi(self) -> float:
        """Boundary-layer width: eq. (14) ``G K / lam`` or eq. (13) ``eps lam^(n-1)``."""
        if self.phi_rule == "balanced":
            return self.g_gain * self.k_gain / self.lam
        return self.epsilon * self.lam ** (self.order - 1)


class _SlidingBase(Controller):
    """Equivalent-control part shared by the family (eqs. 6, 20-23).

    Each output is computed afresh from the model (``f_hat`` carries the rest), so the
    initial output ``u_initial`` matters only as the value held if the first measurement is
    not finite.
    """

    Params = SMCParams

    def reset(self) -> None:
        self._reset_common()
        self._de = Differentiator(self.dt_s, self.p.derivative_filter_s)
        self._dy = Differentiator(self.dt_s, self.p.derivative_filter_s)
        self._dr = Differentiator(self.dt_s, self.p.derivative_filter_s)
        self.phi = self.p.phi

    def _update(self, y, y_d, yd_rate, saturation):
        p = self.p
        e = y - y_d
        edot = self._de(e)
        ydot = self._dy(y)
        if p.order == 2:
            s = edot + p.lam * e
            u_hat = self._dr(yd_rate) - p.lam * edot  # x_d'' - lambda edot (eq. 20)
        else:
            s = e
            u_hat = yd_rate
        f_hat = -p.f_a0 * y - p.f_a1 * ydot
        if s != s:  # overflow of finite but absurd inputs (inf - inf): the base class holds
            return s
        return (-f_hat + p.g_gain * (u_hat + self._switching(s, e, edot))) / p.b_hat

    def _switching(self, s: float, e: float, edot: float) -> float:
        raise NotImplementedError  # pragma: no cover


class SMC(_SlidingBase):
    """Sliding-mode control, eq. (6) / (20): switching term ``-K sign(s)``."""

    name = "smc"

    def _switching(self, s, e, edot):
        return -self.p.k_gain * ((s > 0) - (s < 0))


class SMCBoundaryLayer(_SlidingBase):
    """SMC with boundary layer, eq. (10) / (20): ``-K sat(s / phi)``, phi by eq. (13)/(14)."""

    name = "smc-bl"

    def _switching(self, s, e, edot):
        z = s / self.phi
        return -self.p.k_gain * (1.0 if z > 1 else (-1.0 if z < -1 else z))


class DiagonalFLC(_SlidingBase):
    """Diagonal-type FLC, eq. (28): ``u_fuzz = -K_fuzz(e, edot, lam) sign(s)``.

    Inputs e and edot are normalised by ``e_max`` / ``edot_max`` (eqs. 15, 26) and each
    partitioned into ``n_subsets`` triangular subsets; the rule for the region (E_i, Ė_j)
    outputs a value of magnitude growing with the region's distance from the diagonal
    ``lam_N e + edot = 0`` (Section 3.1), saturating at K (eq. 27).  Product inference and
    centre-of-gravity defuzzification (eq. 45).
    """

    name = "diagonal-flc"

    def reset(self) -> None:
        super().reset()
        p = self.p
        n = p.n_subsets
        self._centres = tuple(-1.0 + 2.0 * i / (n - 1) for i in range(n))
        lam_n = p.lam * p.e_max / p.edot_max  # eq. (32): normalised lambda
        self._table = tuple(
            tuple(-max(-1.0, min(1.0, (lam_n * ce + cd) / (1.0 + lam_n))) for cd in self._centres)
            for ce in self._centres
        )

    def _switching(self, s, e, edot):
        p = self.p
        n = p.n_subsets
        delta = 2.0 / (n - 1)
        mu_e = membership_degrees(e / p.e_max, -1.0 - 0.5 * delta, delta, n)
        mu_d = membership_degrees(edot / p.edot_max, -1.0 - 0.5 * delta, delta, n)
        return p.k_gain * infer_grid(mu_e, mu_d, self._table)


#: largest spacing exponent: beyond it the innermost operating points of 100 subsets come
#: within rounding of each other (and such a characteristic is a switching law anyway)
MAX_SPACING_EXPONENT = 10.0


@dataclass
class SMFLCParams(SMCParams):
    """:class:`SMCParams` plus the shape of SMFLC's transfer characteristic (Section 3.8.2).

    Attributes
    ----------
    characteristic : {"nonlinear", "linear"}
        ``"nonlinear"`` (default): the operating points ``P(s_i, u_i)`` (Section 3.8.1) sit at
        ``s_i = phi sign(c_i) |c_i|^q`` with consequents ``u_i = -K c_i``, for ``n_subsets``
        equally spaced ``c_i`` in [-1, 1]; the segment from ``s_i`` outwards has width
        ``phi_i`` and rise ``k_i = 2K / (n_subsets - 1)``, so its gain is ``k_i / phi_i``.
        ``"linear"``: equally spaced points (q = 1), a straight line of slope ``K / phi``:
        SMFLC is then SMC-BL (eq. 10) under another name, equal to within rounding.
    spacing_exponent : float
        q above, in (0, 10].  ``q < 1`` puts the operating points further apart near s = 0
        (Fig. 13, rule (a) of Section 3.8.2): the gains grow with |s|,
        ``k_1/phi_1 <= k_2/phi_2 <= ... <= k_n/phi_n``, which is eq. (38), a small gain near
        the sliding line and a large one away from it.  The default 0.5 makes the innermost
        gain ``0.577 K / phi`` (below the balanced condition, eq. 14, where the paper asks
        for it) and the outermost ``1.82 K / phi`` (n = 7).  ``q > 1`` crowds the points near
        s = 0 (Fig. 14, rule (b)) and breaks eq. (38).  Unused by ``"linear"``.
    """

    characteristic: Literal["nonlinear", "linear"] = "nonlinear"
    spacing_exponent: float = 0.5

    def validate(self) -> None:
        super().validate()
        require(0 < self.spacing_exponent <= MAX_SPACING_EXPONENT, "spacing_exponent",
                f"must be in (0, {MAX_SPACING_EXPONENT:g}], got {show(self.spacing_exponent)}")


class SMFLC(_SlidingBase):
    """Sliding-mode FLC, eqs. (29)-(30): one input s, ``u_fuzz = -K_fuzz(|s|) sign(s)``.

    The rules ``IF s is LS_i THEN u_fuzz = u_i`` (Section 3.6) over triangular subsets LS_i
    centred on the operating points of :class:`SMFLCParams` (product inference, centre of
    gravity, eq. 45), so between two operating points the characteristic is a straight
    segment, the state-dependent filter of Section 3.8.4 (Fig. 15); beyond ``|s| = phi`` the
    outermost rule holds ``u_fuzz = -+K``.

    Attributes
    ----------
    operating_points : tuple of (float, float)
        The points ``(s_i, u_i)`` of the characteristic: s_i in units of s, u_i the
        switching term there (units of K).
    """

    name = "smflc"
    Params = SMFLCParams

    def reset(self) -> None:
        super().reset()
        p = self.p
        n = p.n_subsets
        q = 1.0 if p.characteristic == "linear" else p.spacing_exponent
        levels = tuple(-1.0 + 2.0 * i / (n - 1) for i in range(n))
        # In units of phi: the input is normalised by phi (Section 3.8.3), so one
        # characteristic serves every layer width.
        self._centres = tuple(math.copysign(abs(c) ** q, c) for c in levels)
        self._outputs = tuple(-c for c in levels)
        self.operating_points = tuple((self.phi * s, p.k_gain * u)
                                      for s, u in zip(self._centres, self._outputs))

    def _switching(self, s, e, edot):
        return self.p.k_gain * infer_table(s / self.phi, self._centres, self._outputs)


# -- iterative learning control ---------------------------------------------------------------
#: most learning trials: the paper's ILC converges in about 10; the run's step cap
#: (rcsmflc.runs.scenario.MAX_STEPS) bounds trials x samples as well
MAX_TRIALS = 1000
#: largest relative degree, samples: an order-10 plant (the LTI plant's bound) behind the
#: longest dead time studied (10 samples) needs 11; the last r + 1 inputs of a trial never
#: learn, so a larger r is a typo rather than a plant
MAX_RELATIVE_DEGREE = 100


@dataclass
class ILCParams:
    """Learning gains of eq. (47) (``q1 = 0``) or eq. (48), and the number of trials.

    Attributes
    ----------
    g1 : float
        Error gain (the paper's g1 of eq. 47, p1 of eq. 48), plant-input units per output unit.
    q1 : float
        Error-derivative gain of eq. (48), input units per (output unit/s).
    trials : int
        Repetitions of the scenario.
    relative_degree : int
        Samples r from applying u(t) to the first output it moves, y(t + r).  0 for a plant
        with feed-through (the welding plant: ``y_t = 0.11 u_t + ...``), 1 for a strictly
        proper one, more behind a dead time.
    derivative_filter_s : float
        Low-pass time constant of the error derivative of eq. (48), s.
    u0 : float or None
        The first trial's input at every sample (the table before any learning), clipped to
        the limits; ``None`` (default): the input that holds the plant at rest where it
        starts (the controller's ``u_initial``).
    """

    g1: float = 0.02
    q1: float = 0.0
    trials: int = 10
    relative_degree: int = 0
    derivative_filter_s: float = 0.0
    u0: float | None = None

    def validate(self) -> None:
        require(1 <= self.trials <= MAX_TRIALS, "trials",
                f"must be in [1, {MAX_TRIALS}], got {show(self.trials)}")
        require(0 <= self.relative_degree <= MAX_RELATIVE_DEGREE, "relative_degree",
                f"must be in [0, {MAX_RELATIVE_DEGREE}], got {show(self.relative_degree)}")


class ILC(Controller):
    """Iterative learning control, eqs. (47)/(48): ``u_{k+1}(t) = u_k(t) + g1 e_k(t + r) +
    q1 e_k'(t + r)`` with the paper's ILC error ``e = y_d - y``.

    Within a trial the input is the learned table (no feedback); :meth:`end_trial` applies
    the learning law.  The runner repeats the scenario ``trials`` times.

    Each input learns from the first output it moved: ``y(t + r)``, r the plant's
    ``relative_degree``, compared with ``y_d(t + r)``, the set-point that output is judged
    against.  The runner applies u(t) and then samples the plant, so the output after u(t)
    reaches the controller as the ``y`` of the next call, t + 1: the stored pairs are
    realigned by one sample in :meth:`end_trial`.  For the welding plant r = 0: its
    ``y_t = 0.11 u_t + 0.22 u_{t-1} + 0.11 u_{t-2} + ...`` moves with u_t in the same sample
    (the feed-through; it is that y_t the metrics compare with y_d(t)).  With eq. (47) the
    trial-to-trial map of the errors is then ``e_{k+1} = (I - g1 H) e_k``, H the lower
    triangular Toeplitz matrix of the plant's Markov parameters h_r, h_{r+1}, ...: its
    diagonal ``1 - g1 h_r`` (h_0 = 0.11 for welding) is the contraction eq. (47) promises, exactly
    at the first sample and in Arimoto's lambda-norm.  Learning from the output before u(t)
    (y(t - 1), which u(t) cannot move) leaves that diagonal at 1: the first sample's
    correction then grows every trial by the same amount and never converges.  The last
    r + 1 inputs of a trial produce no output the trial measures (the run ends on the step
    that would show it); they take the correction of the last input that did.
    """

    name = "ilc"
    Params = ILCParams

    def reset(self) -> None:
        self._reset_common(self.p.u0)
        self._u_untrained = self.u  # the table's value where no trial has reached yet
        self.trial = 0
        self._table: list[float] = []
        self._ys: list[float] = []
        self._yds: list[float] = []
        self._k = 0

    @property
    def trials(self) -> int:
        return self.p.trials

    def _update(self, y, y_d, yd_rate, saturation):
        self._ys.append(y)
        self._yds.append(y_d)
        k = self._k
        self._k += 1
        return self._table[k] if k < len(self._table) else self._table_end()

    def _table_end(self) -> float:
        """The input past the learned table's end: its last value, or before any learning
        the initial output."""
        return self._table[-1] if self._table else self._u_untrained

    def trial_errors(self) -> list[float]:
        """The trial's errors ``e(t + r) = y_d(t + r) - y(t + r)``, one per input that moved a
        measured output (index t), as :meth:`end_trial` learns from them."""
        r = self.p.relative_degree
        # y after u(t + r) is the y of call t + r + 1
        return [yd - y for yd, y in zip(self._yds[r:], self._ys[r + 1:])]

    def end_trial(self) -> None:
        err = self.trial_errors()
        n = len(self._ys)
        table = self._table + [self._table_end()] * (n - len(self._table))
        p = self.p
        d = Differentiator(self.dt_s, p.derivative_filter_s)
        step = [p.g1 * e + p.q1 * d(e) for e in err]
        # inputs whose output the trial did not measure keep the last measured correction
        step += [step[-1] if step else 0.0] * (n - len(step))
        self._table = [self._clip(u + du) for u, du in zip(table, step)]
        self._ys = []
        self._yds = []
        self._k = 0
        self.trial += 1
        self.events += 1


# -- no control ----------------------------------------------------------------------------------
@dataclass
class NoneParams:
    """A constant output (``u0``): the hybrid's PD + feedforward alone, or open loop.

    ``u0`` left at ``None`` (default) is the input that holds the plant at rest where it
    starts (the controller's ``u_initial``, clipped to the limits; 0 on the rover).
    """

    u0: float | None = None


class NoControl(Controller):
    """No adaptive action: a constant output ``u0`` (``--controller none``)."""

    name = "none"
    Params = NoneParams

    def reset(self) -> None:
        self._reset_common(self.p.u0)

    def _update(self, y, y_d, yd_rate, saturation):
        return self.u
