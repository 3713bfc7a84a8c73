"""The one interface every controller implements, and the registry of controllers by name.

A controller is called once per plant sample::

    u = ctrl.update(y, y_d, yd_rate, saturation)

with the measured output ``y``, the set-point ``y_d`` and its rate ``yd_rate`` (units/s), and
``saturation`` = +1 / -1 / 0 when the actuator was at its upper / lower limit / free on the
previous sample (for anti-windup).  The error convention is ``e = y - y_d`` everywhere.

Every controller exposes the same inspection attributes so the runner and the recording
treat them alike: ``mode`` (+1 increase, -1 decrease, 0 for laws without one), ``delta``,
``universe_lo``/``universe_hi`` (NaN where not applicable), ``events`` and ``crossings``.
They change only together with ``events`` (an event is when a law acts), so the runner
records them at those steps only.

A non-finite measurement never reaches the plant: :meth:`Controller.update` holds the last
output, counts the sample in ``held_nonfinite`` and the runner reports it (the JSON's
``held_nonfinite_measurements``); so does a NaN produced inside a law by overflow.

A controller that takes over a plant at rest starts from the input that holds it there
(bumpless transfer): ``u_initial``, given by the runner from the plant (a discrete plant's
:attr:`~rcsmflc.plants.lti.LTIPlant.u_initial`; 0 for the rover's adaptive term, whose
feedforward carries the rest).  A law's own initial output (``u0``, PID's ``u_bias``)
overrides it when set; left at ``None`` it is ``u_initial``, clipped to the limits.
"""

from __future__ import annotations

import math
from typing import Any

from ..config import ConfigError, build

NAN = float("nan")


class Controller:
    """Base class: shared bookkeeping, the non-finite guard and inspection attributes.

    Subclasses implement :meth:`_update` and :meth:`reset`.

    Parameters
    ----------
    params : dataclass
        The controller's :attr:`Params`, validated.
    dt_s : float
        Sample period, s.
    u_min, u_max : float
        Actuator limits, plant-input units.
    u_initial : float
        The input that holds the plant at rest where it starts (plant-input units): the
        output a law starts from unless its parameters set one (see the module docstring).
    """

    #: registry name, e.g. ``"rcsmflc"``
    name: str = ""
    #: parameter dataclass of the controller
    Params: type = object
    #: parameters without which it cannot be built at all (the rule base's file), for the
    #: tests and benchmarks that build every controller; empty for a law with full defaults
    REQUIRED_EXAMPLE: dict = {}

    def __init__(self, params: Any, dt_s: float, u_min: float, u_max: float,
                 u_initial: float = 0.0) -> None:
        if not (dt_s > 0 and math.isfinite(dt_s)):
            raise ConfigError(f"sample period must be > 0, got {dt_s}")
        if not u_min < u_max:
            raise ConfigError(f"u_min must be < u_max, got {u_min} >= {u_max}")
        if not math.isfinite(u_initial):
            raise ConfigError(f"u_initial must be finite, got {u_initial}")
        self.p = params
        self.dt_s = float(dt_s)
        self.u_min = float(u_min)
        self.u_max = float(u_max)
        self.u_initial = float(u_initial)
        self.reset()

    # -- inspection state shared by all controllers ---------------------------------------
    def _reset_common(self, u0: float | None = None) -> None:
        """Reset the inspection state; the output starts at ``u0`` (``None``:
        :attr:`u_initial`), clipped to the limits."""
        self.u = self._initial_output(u0)
        self.mode = 0
        self.delta = NAN
        self.sigma = NAN  # the robust RC-SMFLC's predicted error; NaN for the other laws
        self.universe_lo = NAN
        self.universe_hi = NAN
        self.events = 0
        self.crossings = 0
        self.held_nonfinite = 0

    def _initial_output(self, u0: float | None) -> float:
        """``u0`` (``None``: :attr:`u_initial`) clipped to the limits: where a law starts."""
        return self._clip(float(self.u_initial if u0 is None else u0))

    def _clip(self, u: float) -> float:
        """``u`` within the actuator limits (a law's target; :meth:`_limit` also holds NaN
        and sets the output)."""
        return min(max(u, self.u_min), self.u_max)

    def reset(self) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def update(self, y: float, y_d: float, yd_rate: float = 0.0, saturation: int = 0) -> float:
        """One control update; returns the plant input, finite and within the limits."""
        if (y - y) + (y_d - y_d) + (yd_rate - yd_rate) != 0.0:  # NaN if any is NaN or inf
            return self._hold()
        return self._limit(self._update(y, y_d, yd_rate, saturation))

    def _hold(self) -> float:
        """A NaN/inf measurement must not reach the actuator nor the law's memory: hold the
        last output and count the sample."""
        self.held_nonfinite += 1
        return self.u

    def _limit(self, u: float) -> float:
        """The law's output made safe: a NaN (finite but absurd inputs can overflow inside a
        law, inf - inf) is held and counted, +-inf saturates like any demand past the
        limits."""
        if u != u:
            return self._hold()
        if u > self.u_max:
            u = self.u_max
        elif u < self.u_min:
            u = self.u_min
        self.u = u
        return u

    def _update(self, y: float, y_d: float, yd_rate: float, saturation: int) -> float:
        raise NotImplementedError  # pragma: no cover

    def end_trial(self) -> None:
        """Called by the runner between repeated trials (iterative learning); no-op here."""


# -- registry -------------------------------------------------------------------------------
_REGISTRY: dict[str, type[Controller]] = {}


def register(*classes: type[Controller]) -> dict[str, type[Controller]]:
    """Add controllers to the registry, each under its ``name``; returns the registry.

    Called once, where the package is assembled (:mod:`rcsmflc.control`): the registry
    imports no law, so a law may import this module and nothing runs in a circle."""
    for cls in classes:
        _REGISTRY[cls.name] = cls
    return _REGISTRY


def names() -> list[str]:
    """Registered controller names."""
    return sorted(_REGISTRY)


def get(name: str) -> type[Controller]:
    """The controller class registered as ``name`` (ConfigError if unknown)."""
    try:
        return _REGISTRY[name]
    except KeyError:
        raise ConfigError(
            f"controller.name: unknown controller {name!r} (allowed: {', '.join(sorted(_REGISTRY))})"
        ) from None


def parse_list(text: str, field: str = "--controllers") -> list[str]:
    """``"A,B,..."`` as registered controller names, each once (ConfigError naming ``field``)."""
    names = [n.strip() for n in text.split(",")]
    if not all(names):
        raise ConfigError(f"{field}: empty name in {text!r}")
    for n in names:
        try:
            get(n)
        except ConfigError as exc:
            raise ConfigError(str(exc).replace("controller.name", field, 1)) from None
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise ConfigError(f"{field}: {', '.join(dup)} given twice")
    return names


def make(name: str, params: dict | None, dt_s: float, u_min: float, u_max: float,
         where: str = "controller", u_initial: float = 0.0) -> Controller:
    """Build controller ``name`` from a parameter mapping (validated); ``u_initial`` is the
    input that holds the plant at rest where it starts (see :class:`Controller`)."""
    cls = get(name)
    return cls(build(cls.Params, params or {}, where), dt_s, u_min, u_max, u_initial)

