"""Any discrete linear time-invariant plant ``G(z^-1) = B(z^-1) / A(z^-1)`` (SISO).

``num = (b_0, b_1, ...)`` and ``den = (1, a_1, a_2, ...)`` are the coefficients of
``z^0, z^-1, ...``; the plant is the difference equation

    y_k = -a_1 y_{k-1} - ... - a_n y_{k-n} + b_0 u_k + b_1 u_{k-1} + ... + b_m u_{k-m}

Leading zeros of ``num`` are a pure delay of that many samples (``num = (0, 0, 1)`` is
``y_k = u_{k-2}``).  The welding plant (:mod:`rcsmflc.plants.welding`) is this plant with the
paper's coefficients.  The controller never sees the coefficients.

The coefficient checks (:func:`check_coefficients`) live here, next to the plant they
guard, so that a library user's plant is checked as a scenario's ``[lti]`` section is.
"""

from __future__ import annotations

import math
import types
from collections import deque
from collections.abc import Sequence

import numpy as np

from ..config import require, show
from .base import Observation, PlantFault

#: order of the plant, max(len(num without its leading zeros), len(den)) - 1: the paper's
#: thermal outputs are of order 1-2, the issue's plant families of order 2 (issue 12 sets
#: this bound); the roots of a polynomial of high degree, which the stability check
#: computes, are ever more sensitive to its coefficients
MAX_ORDER = 10
#: pure delay (leading zeros of num), samples: the issue's family goes to 10; 10,000 is
#: 100 s at the welding plant's 10 ms, longer than any shipped run; the delay line holds
#: one float per sample of delay
MAX_DELAY_SAMPLES = 10_000
#: |coefficient|: the welding plant's are below 2; 1e6 keeps every product with an input
#: (at most 1e6 by the scenario's bounds) far from overflow
MAX_ABS_COEFF = 1e6
#: a pole is unstable from |z| = 1 on (an integrator, z = 1, included); ``allow_unstable``
#: lifts the refusal, and a diverging output then stops the run as a plant fault.  Poles are
#: refused from |z| = 1 - 1e-6 on: numpy.roots puts a double pole at z = 1 at 1 +- 1.5e-8
#: (sqrt of the float epsilon), either side of the circle, and a pole at 1 - 1e-6 decays
#: over 1e6 samples, the run's step cap: within any run it is an integrator
STABLE_RADIUS = 1.0 - 1e-6


def split_delay(num: Sequence[float]) -> tuple[int, tuple[float, ...]]:
    """The pure delay of ``num`` (its leading zeros, samples) and the coefficients after it."""
    d = 0
    while d < len(num) and num[d] == 0.0:
        d += 1
    return d, tuple(float(c) for c in num[d:])


def order(num: Sequence[float], den: Sequence[float]) -> int:
    """The plant's order without its pure delay: ``max(len(B without delay), len(A)) - 1``."""
    return max(len(split_delay(num)[1]), len(den)) - 1


def poles(den: Sequence[float]) -> np.ndarray:
    """The poles of ``1 / A(z^-1)``: the roots of ``z^n A(z^-1) = z^n + a_1 z^(n-1) + ...``."""
    return np.roots(np.asarray(den, dtype=float)) if len(den) > 1 else np.zeros(0)


def dc_gain(num: Sequence[float], den: Sequence[float]) -> float:
    """``G(z = 1) = sum(num) / sum(den)``; ``inf`` (signed) with a pole at z = 1 and a
    numerator that does not cancel it, ``nan`` when both sums are 0 (0/0)."""
    b, a = sum(num), sum(den)
    if a == 0.0:
        return math.nan if b == 0.0 else math.copysign(math.inf, b)
    return b / a


def rest_input(num: Sequence[float], den: Sequence[float], y0: float) -> float:
    """The input that holds the output at ``y0`` at rest: ``y0 / dc_gain``; 0 if the DC
    gain is 0 (which holds only ``y0 = 0`` at rest) or not finite (an integrator rests at
    any output with no input)."""
    g = dc_gain(num, den)
    return y0 / g if math.isfinite(g) and g != 0.0 else 0.0


def check_coefficients(num: Sequence[float], den: Sequence[float],
                       allow_unstable: bool = False) -> None:
    """Refuse coefficients that make no plant, or a plant this package cannot run.

    Raises
    ------
    ConfigError
        A ``ValueError`` naming ``num`` or ``den`` (a scenario prefixes ``lti.``): an empty
        or all-zero ``num``, ``den[0] != 1``, an order above :data:`MAX_ORDER`, a delay
        above :data:`MAX_DELAY_SAMPLES`, a coefficient beyond :data:`MAX_ABS_COEFF` (or not
        finite), or a pole at |z| >= :data:`STABLE_RADIUS` unless ``allow_unstable``.
    """
    for field, coeffs in (("num", num), ("den", den)):
        require(len(coeffs) > 0, field, "must list at least one coefficient (of z^0, z^-1, ...)")
        for i, c in enumerate(coeffs):
            require(math.isfinite(c) and abs(c) <= MAX_ABS_COEFF, f"{field}[{i}]",
                    f"must be finite and within +-{show(MAX_ABS_COEFF)}, got {show(c)}")
    # den[0] multiplies y_k: 0 leaves y_k undefined (no plant); any other value is refused
    # rather than divided out, so that the coefficients written are the ones that run
    require(den[0] != 0.0, "den[0]", "must be 1 (the coefficient of y_k), got 0: the "
            "difference equation would not define y_k")
    require(den[0] == 1.0, "den[0]", f"must be 1 (the coefficient of y_k), got {show(den[0])}: "
            f"divide num and den by {show(den[0])}")
    delay, rest = split_delay(num)
    require(len(rest) > 0, "num", "must have a nonzero coefficient (all zero: the input "
            "would not reach the output)")
    require(delay <= MAX_DELAY_SAMPLES, "num", f"has {delay} leading zeros (a delay of "
            f"{delay} samples), more than {MAX_DELAY_SAMPLES}")
    n = order(num, den)
    require(n <= MAX_ORDER, "num" if len(rest) > len(den) else "den",
            f"makes a plant of order {n}, more than {MAX_ORDER} "
            f"(order = max(len(num) - leading zeros, len(den)) - 1)")
    if not allow_unstable:
        p = poles(den)
        worst = float(np.max(np.abs(p))) if len(p) else 0.0
        require(worst < STABLE_RADIUS, "den", f"has a pole at |z| = {worst:.6g}, not inside "
                f"the unit circle (|z| < {show(STABLE_RADIUS)}): an unstable plant; allow it "
                f"with allow_unstable = true")


class LTIPlant:
    """The difference equation of ``G(z^-1)`` behind the :class:`~rcsmflc.plants.base.Plant`
    interface.

    Parameters
    ----------
    num, den : sequence of float
        Coefficients of ``z^0, z^-1, ...`` of the numerator and denominator, ``den[0] = 1``
        (checked by :func:`check_coefficients`).
    sample_period_s : float
        Time per sample (the model is per sample; this sets the time axis), s.
    u_min, u_max : float
        Input limits, input units.
    y0 : float
        Initial output, output units; the plant starts at rest at the equilibrium for
        ``y0`` (every past input :attr:`u_initial`, every past output ``y0``); with a DC
        gain of 0 only ``y0 = 0`` is a rest (a scenario refuses another).
    noise_std : float
        Gaussian measurement noise on y (seeded), output units.
    allow_unstable : bool
        Accept poles on or outside the unit circle.

    Attributes
    ----------
    dc_gain : float
        ``G(1)``, output units per input unit (:func:`dc_gain`).
    u_initial : float
        The input that holds ``y0`` at rest (:func:`rest_input`), input units.
    delay : int
        The pure delay, samples (the leading zeros of ``num``).
    """

    discrete = True

    def __init__(self, num: Sequence[float], den: Sequence[float], sample_period_s: float,
                 u_min: float, u_max: float, y0: float = 0.0, noise_std: float = 0.0,
                 allow_unstable: bool = False) -> None:
        check_coefficients(num, den, allow_unstable)
        self.num = tuple(float(c) for c in num)
        self.den = tuple(float(c) for c in den)
        self.delay, b = split_delay(self.num)
        self._b0 = b[0]
        self._b = b[1:]
        self._a = self.den[1:]
        self.dt_s = sample_period_s
        self.u_min = u_min
        self.u_max = u_max
        self.y0 = y0
        self.noise_std = noise_std
        self.dc_gain = dc_gain(self.num, self.den)
        self.u_initial = rest_input(self.num, self.den, y0)
        self.saturation = 0
        # step(u): apply input u (clipped to the limits) for one sample; see _step_source
        self.step = types.MethodType(_compile_step(self._a, self._b0, self._b, self.delay), self)
        self.reset(0)

    def reset(self, seed: int) -> Observation:
        self._rng = np.random.default_rng(seed)
        u0 = self.u_initial
        # newest first: _y[i] = y_{k-1-i}, _u[i] = v_{k-1-i} (v = the delayed input)
        self._y = [self.y0] * len(self._a)
        self._u = [u0] * len(self._b)
        self._line = deque([u0] * self.delay)
        self.k = 0
        return Observation(self.y0, self.y0)

    def _diverged(self, y: float) -> None:
        raise PlantFault(f"step {self.k}: the output diverged (y = {y}): an unstable plant "
                         f"(largest pole |z| = {float(np.abs(poles(self.den)).max()):.6g})")


def _step_source(a: tuple[float, ...], b0: float, b: tuple[float, ...], delay: int) -> str:
    """The source of the plant's ``step(self, u)``: the difference equation written out
    for these coefficients (as exact float literals), like the welding plant's former
    hand-written one.  A loop over the coefficient lists was 1.29 us a sample against the
    hand-written 0.79 us; this one takes 0.72-0.77 (order 2, min of 7 rounds of 20,000
    steps, run in turn in one process).
    The terms are summed in the order -a_1 y_{k-1} ... + b_0 u_k + b_1 u_{k-1} ..., which
    gives the welding plant's former results bit for bit.
    """
    ys = [f"y{i}" for i in range(1, len(a) + 1)]
    us = [f"u{i}" for i in range(1, len(b) + 1)]
    terms = [f"- ({c!r}) * {v}" for c, v in zip(a, ys)] + [f"+ ({b0!r}) * u"]
    terms += [f"+ ({c!r}) * {v}" for c, v in zip(b, us)]
    lines = [
        "def step(self, u):",
        "    if not isfinite(u):",
        "        raise PlantFault(f'step {self.k}: non-finite input u={u} refused')",
        "    self.saturation = 1 if u >= self.u_max else (-1 if u <= self.u_min else 0)",
        "    u = min(max(u, self.u_min), self.u_max)",
    ]
    if delay:  # v_k = u_{k-delay}: the line holds the last `delay` inputs, oldest first
        lines += ["    line = self._line", "    line.append(u)", "    u = line.popleft()"]
    if ys:
        lines.append(f"    {', '.join(ys)}, = self._y")
    if us:
        lines.append(f"    {', '.join(us)}, = self._u")
    lines.append("    y = " + " ".join(terms).removeprefix("+ "))
    if ys:
        lines.append(f"    self._y = [{', '.join(['y', *ys[:-1]])}]")
    if us:
        lines.append(f"    self._u = [{', '.join(['u', *us[:-1]])}]")
    lines += [
        "    self.k += 1",
        "    if not isfinite(y):",
        "        self._diverged(y)",
        "    ym = y + self._rng.normal(0.0, self.noise_std) if self.noise_std > 0 else y",
        "    return Observation(ym, y)",
    ]
    return "\n".join(lines) + "\n"


def _compile_step(a, b0, b, delay):
    namespace = {"isfinite": math.isfinite, "PlantFault": PlantFault, "Observation": Observation}
    exec(compile(_step_source(a, b0, b, delay), "<rcsmflc.plants.lti step>", "exec"), namespace)
    return namespace["step"]
