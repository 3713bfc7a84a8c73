"""How low welding-step's IAE can go for a law that searches for its input: a bound, and
what the law's event period trades.

    python tools/welding_bound.py [--part floor|oracle|law|all]

``floor``
    The least IAE on welding-step of *any* input sequence, by linear programming: the
    plant is linear, so its output is its impulse response (read from the plant by stepping
    it) convolved with the input, and least IAE with the input within bounds is a linear
    programme (``scipy.optimize.linprog``; scipy comes with dm-control).  It is solved with
    the torch's limits (the floor under every controller, the tuned PI included) and with
    the input capped at multiples of u*: the plant's impulse response is positive, so an
    input that never exceeds u* keeps y below its response to u* held from the first
    sample, and no controller that does not overdrive the torch beats that.  Each optimum
    input is replayed through :func:`rcsmflc.runs.runner.run` (the IAE given is the replay's).
    Then the same with the input's first 1, 2 and 3 event periods fixed to RC-SMFLC's own
    opening on welding-step: what the rest of the run could still reach after the moves a
    model-free law makes before the plant's answer can size the next.
``oracle``
    The best IAE on welding-step of an *oracle search*: a law shaped like RC-SMFLC's reach
    that is told the answer.  From u = 0 it acts once per event period on the period's mean
    error, its first step the law's first (``initial_width_frac`` x range / ``n_subsets``),
    each next step ``growth`` times the last, spread over the period (``interpolate``);
    at the first event whose predicted error ``ebar + lead_s * d(ebar)/dt`` is not below 0
    drops the torch to its lower limit for ``drop_samples`` samples (to stop the rise the
    climb has wound up) and then holds u* (the exact input that holds 50 K/s, from the
    plant's DC gain).  Knowing u* is what RC-SMFLC has to find by its bracket search; here
    it is free.  ``growth``, ``lead_s`` and ``drop_samples`` are searched over a grid per
    cell, so each figure is the best any such search can do at that event period and first
    step.  The runs go through
    :func:`rcsmflc.runs.runner.run`, so the plant, its limits and the IAE are the real ones.
``law``
    RC-SMFLC itself with one parameter moved toward what the oracle needs (a shorter event
    period, a larger first step), the rest shipped: welding-step's IAE, settling and TV; the
    worst graded rover phase's IAE against the tuned PI; the noisy rover's worst settling
    (sigma = 0.02 m/s, seeds 0-3); the welding family's cells that do not converge
    (``tools/against_pi.py``).

The target of issue 12 is 3 x the least-IAE PI's IAE (``tools/tune_pi.py``).  The oracle and
law parts take about half a minute each on one core (the oracle grid is 2646 runs of 15 s of
plant time), the floor a few seconds.
"""

from __future__ import annotations

import argparse
import itertools
import math
import sys
from dataclasses import dataclass, field

import numpy as np
from against_pi import failed_plants, family_failures, fmt, run_summary

from rcsmflc.control import base as controllers
from rcsmflc.control.base import Controller, register
from rcsmflc.control.rc_params import RCParams
from rcsmflc.runs import scenario as scenarios
from rcsmflc.runs.runner import discrete_plant, run

SCENARIO = "welding-step"
#: the searched grid of the oracle: step growth per event, and the switch's lead (s)
GROWTHS = (1.5, 2.0, 3.0, 4.0, 6.0, 8.0)
LEADS_S = (0.0, 0.01, 0.02, 0.03, 0.05, 0.08, 0.1)
DROPS = (0, 1, 2, 3, 4, 6, 8)
EVENT_PERIODS_S = (0.01, 0.02, 0.04)
#: first steps, as multiples of the law's own first step
FIRST_STEP_MULTIPLES = (1.0, 3.5, 10.0)
#: the floor's input ceilings, as multiples of u* (the torch's own limit is a row too)
CEILINGS = (1.0, 1.25, 1.5, 2.0, 3.0)
#: the floor's horizon, samples: its last FLOOR_TAIL inputs are u* (the plant has settled;
#: the replay holds u* to the scenario's end)
FLOOR_HORIZON = 300
FLOOR_TAIL = 50
#: the law's opening: the floor with the input's first this many events the law's own
OPENING_EVENTS = (1, 2, 3)


@dataclass
class OracleParams:
    """The oracle search (see the module docstring); ``u_star`` in plant-input units."""

    u_star: float = 0.0
    first_step: float = 0.1
    growth: float = 2.0
    lead_s: float = 0.05
    event_period_s: float = 0.04
    drop_samples: int = 0


class OracleSearch(Controller):
    """Exponential reach, a drop, then the exact equilibrium input: not a controller, a
    bound."""

    name = "oracle-search"
    Params = OracleParams

    def reset(self) -> None:
        self._reset_common()
        self._m = max(1, round(self.p.event_period_s / self.dt_s))
        self._left, self._sum = self._m, 0.0
        self._prev = math.nan
        self._step, self._du, self._done = self.p.first_step, 0.0, False
        self._drop = self.p.drop_samples

    def _settle(self) -> float:
        """After the climb: the torch cut for ``drop_samples`` samples, then u* held."""
        self._done = True
        self._drop -= 1
        return self.u_min if self._drop >= 0 else self.p.u_star

    def _update(self, y: float, y_d: float, yd_rate: float, saturation: int) -> float:
        if self._done:
            return self._settle()
        self._sum += y - y_d
        self._left -= 1
        if self._left:
            return self.u + self._du
        period_s = self._m * self.dt_s
        ebar, self._sum, self._left = self._sum / self._m, 0.0, self._m
        prev, self._prev = self._prev, ebar
        rate = 0.0 if prev != prev else (ebar - prev) / period_s
        self.events += 1
        if ebar + self.p.lead_s * rate >= 0.0:
            return self._settle()
        target = min(self.u + self._step, self.u_max)
        self._step *= self.p.growth
        self._du = (target - self.u) / self._m
        return self.u + self._du


@dataclass
class PlaybackParams:
    """An input sequence, then its last value held."""

    inputs: list[float] = field(default_factory=lambda: [0.0])


class Playback(Controller):
    """Plays ``inputs`` back, one per sample, whatever the output: a floor's optimum input
    replayed through the real plant and metrics."""

    name = "playback"
    Params = PlaybackParams

    def reset(self) -> None:
        self._reset_common()
        self._k = 0

    def _update(self, y: float, y_d: float, yd_rate: float, saturation: int) -> float:
        u = self.p.inputs[min(self._k, len(self.p.inputs) - 1)]
        self._k += 1
        return u


# the tool's two controllers join the registry, so `run` and the CLI can build them by name
register(OracleSearch, Playback)


def impulse_response(plant, n: int) -> np.ndarray:
    """The first ``n`` samples of the plant's response to a unit input pulse at rest (its
    noise-free output, as recorded after each input)."""
    plant.reset(0)
    u0, y0 = plant.u_initial, plant.y0
    return np.array([plant.step(u0 + (k == 0)).y_true - y0 for k in range(n)])


def least_iae(h: np.ndarray, y_d: float, dt_s: float, u_lo: float, u_hi: float,
              u_star: float, opening: np.ndarray | None = None) -> tuple[np.ndarray, float]:
    """The input sequence of least IAE, and that IAE, for a step to ``y_d`` from rest at 0, the input in
    ``[u_lo, u_hi]``, its last :data:`FLOOR_TAIL` samples u*, its first samples ``opening``
    if given: minimise sum(t) dt with ``t >= |G u - y_d|``, G the convolution by ``h``, as
    a linear programme."""
    from scipy.optimize import linprog  # only this part needs it

    n = len(h)
    conv = np.zeros((n, n))
    for k in range(n):
        conv[k, :k + 1] = h[k::-1]
    eye = np.eye(n)
    fixed = [] if opening is None else [(float(v), float(v)) for v in opening]
    free = [(u_lo, u_hi)] * (n - FLOOR_TAIL - len(fixed))
    res = linprog(np.r_[np.zeros(n), np.full(n, dt_s)],
                  A_ub=np.block([[conv, -eye], [-conv, -eye]]),
                  b_ub=np.r_[np.full(n, y_d), np.full(n, -y_d)],
                  bounds=fixed + free + [(u_star, u_star)] * FLOOR_TAIL
                  + [(0.0, None)] * n, method="highs")
    if res.status != 0:
        raise RuntimeError(f"linprog: {res.message}")
    return res.x[:n], float(res.fun)


def replayed_iae(u: np.ndarray) -> float:
    """welding-step's IAE with the input sequence ``u`` played back (:class:`Playback`)
    through the real plant and metrics."""
    return _phase([f"controller.playback.inputs={[round(float(v), 12) for v in u]!r}"],
                  "playback")["iae"]


def floor() -> str:
    scn = scenarios.load(SCENARIO)
    plant = discrete_plant(scn)
    y_d = scn.phases[0].end
    u_star = y_d / plant.dc_gain
    w = scn.welding
    h = impulse_response(plant, FLOOR_HORIZON)
    pi_iae = _phase([], "pid")["iae"]
    law_run = run(scenarios.load(SCENARIO))
    law, law_top = law_run.summary["phases"][0]["iae"], float(law_run.trace.u.max())

    def replay(u_hi: float, opening=None) -> tuple[float, float]:
        u, _ = least_iae(h, y_d, w.sample_period_s, w.u_min, u_hi, u_star, opening)
        return replayed_iae(u), float(u.max())

    out = [f"### The least IAE of any input on {SCENARIO} (linear programme, replayed)", "",
           f"u* = {u_star:.4g} kW; the impulse response's least sample {h.min():.3g} (> 0: "
           f"y rises with u at every sample); target 3 x PI = {3 * pi_iae:.3g} (PI "
           f"{pi_iae:.3g}); RC-SMFLC, shipped: {law:.3g}.", "",
           "| the input may reach | least IAE | largest input of the optimum, kW |",
           "|---|---|---|"]
    iae, top = replay(w.u_max)
    out.append(f"| the torch's limit, {w.u_max:g} kW | {iae:.3g} (the PI: "
               f"{pi_iae / iae:.2f}x this) | {top:.3g} |")
    for c in CEILINGS:
        iae, top = replay(c * u_star)
        out.append(f"| {c:g} x u* ({c * u_star:.3g} kW) | {iae:.3g} | {top:.3g} |")
    iae, top = replay(law_top)
    out.append(f"| RC-SMFLC's own largest input, {law_top / u_star:.3g} x u* ({law_top:.3g} kW) "
               f"| {iae:.3g} | {top:.3g} |")
    # the least ceiling that lets some input meet the target: bisection (the floor falls
    # as the ceiling rises)
    lo, hi = 1.0, CEILINGS[-1]
    while hi - lo > 1e-3:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if replay(mid * u_star)[0] <= 3 * pi_iae else (mid, hi)
    out += ["", f"The least ceiling at which some input meets the target: {hi:.3g} x u* "
            f"({hi * u_star:.3g} kW).", "",
            f"### The same with the input's first samples RC-SMFLC's own (its opening on "
            f"{SCENARIO}, before the plant has answered enough to size a move)", "",
            "| the input's first ... are the law's | y when it ends, K/s | least IAE, "
            f"within {w.u_max:g} kW | within 2 x u* |", "|---|---|---|---|"]
    m = round(RCParams().event_period_s / w.sample_period_s)
    for events in OPENING_EVENTS:
        k = events * m
        out.append(f"| {events} event{'s' * (events > 1)} ({k * w.sample_period_s * 1e3:.0f} ms)"
                   f" | {law_run.trace.y[k - 1]:.2g} | "
                   f"{replay(w.u_max, law_run.trace.u[:k])[0]:.3g} | "
                   f"{replay(2.0 * u_star, law_run.trace.u[:k])[0]:.3g} |")
    return "\n".join(out)


def _phase(sets: list[str], controller: str) -> dict:
    return run(scenarios.load(SCENARIO, sets, controller)).summary["phases"][0]


def oracle() -> str:
    scn = scenarios.load(SCENARIO)
    plant = discrete_plant(scn)
    u_star = scn.phases[0].end / plant.dc_gain
    w = scn.welding
    # the law's own first step: its delta as built for this plant
    first = controllers.make("rcsmflc", {}, w.sample_period_s, w.u_min, w.u_max,
                             u_initial=plant.u_initial).delta
    pi_iae = _phase([], "pid")["iae"]
    law = _phase([], "rcsmflc")
    out = [f"### The oracle search on {SCENARIO}: best IAE over growth x lead x drop", "",
           f"u* = {u_star:.4g} kW given; the law's first step {first:.3g} kW; "
           f"target 3 x PI = {3 * pi_iae:.3g} (PI {pi_iae:.3g}); "
           f"RC-SMFLC, shipped: {law['iae']:.3g}.", "",
           "| event period | " + " | ".join(f"first step {k:g}x ({k * first:.3g} kW)"
                                         for k in FIRST_STEP_MULTIPLES) + " |",
           "|---" * (len(FIRST_STEP_MULTIPLES) + 1) + "|"]
    key = "controller.oracle-search."
    for period_s in EVENT_PERIODS_S:
        row = [f"{1000 * period_s:g} ms"]
        for k in FIRST_STEP_MULTIPLES:
            best = min(
                (_phase([f"{key}u_star={u_star!r}", f"{key}first_step={k * first!r}",
                         f"{key}growth={g!r}", f"{key}lead_s={h!r}",
                         f"{key}event_period_s={period_s!r}", f"{key}drop_samples={d}"],
                        "oracle-search")["iae"], g, h, d)
                for g, h, d in itertools.product(GROWTHS, LEADS_S, DROPS))
            row.append(f"{best[0]:.3g} (growth {best[1]:g}, lead {best[2]:g} s, "
                       f"drop {best[3]})")
        out.append("| " + " | ".join(row) + " |")
    return "\n".join(out)


#: the law's parameters the ``law`` part moves, one at a time, shipped value first
TRADES = (("event_period_s", (0.04, 0.02, 0.01)), ("initial_width_frac", (0.1, 0.35, 1.0)))


def _rover_worst(sets: list[str], seeds: int) -> tuple[float, float]:
    """Worst graded-phase IAE ratio to the tuned PI (noise-free) and worst settling time with
    sigma = 0.02 m/s noise, seeds 0..seeds-1, over rover-uphill and rover-downhill."""
    ratio = settle = 0.0
    for name in ("rover-uphill", "rover-downhill"):
        a, b = run_summary(name, sets, "rcsmflc"), run_summary(name, [], "pid")
        if isinstance(a, str) or isinstance(b, str):
            return math.inf, math.inf
        ratio = max([ratio] + [pa["iae"] / pb["iae"]
                               for pa, pb in zip(a["phases"][1:], b["phases"][1:])])
        for seed in range(seeds):
            s = run_summary(name, sets + ["noise.velocity_std=0.02"], "rcsmflc", seed)
            if isinstance(s, str):
                return ratio, math.inf
            for ph in s["phases"][1:]:
                st = ph["settling_time_s"]
                settle = max(settle, math.inf if st is None else st)
    return ratio, settle


def law(seeds: int = 4) -> str:
    out = ["### RC-SMFLC with one parameter moved: welding-step against the rover and the family",
           "", "| parameter | welding-step IAE / settling s / TV | rover graded IAE, worst ×PI "
           f"| noisy rover worst settling s (seeds 0-{seeds - 1}) | welding family: not "
           "converged |", "|---|---|---|---|---|"]
    for key, values in TRADES:
        for i, value in enumerate(values):
            sets = [f"controller.{key}={value!r}"]
            w = _phase(sets, "rcsmflc")
            ratio, settle = _rover_worst(sets, seeds)
            fails = failed_plants(family_failures("rcsmflc", sets, ("welding-step",)))
            out.append(f"| {key} = {value:g}{' (shipped)' if i == 0 else ''} | "
                       f"{w['iae']:.3g} / {fmt(w['settling_time_s'])} / {w['control_tv']:.3g} | "
                       f"{ratio:.2f} | {settle:.3g} | {', '.join(fails) or 'none'} |")
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--part", default="all", choices=("floor", "oracle", "law", "all"))
    a = ap.parse_args(argv)
    for name, fn in (("floor", floor), ("oracle", oracle), ("law", law)):
        if a.part in (name, "all"):
            print(fn(), end="\n\n", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
