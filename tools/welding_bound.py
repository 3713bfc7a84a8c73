"""How low welding-step's IAE can go for a law that searches for its input: a bound, and
what the law's event period trades.

    python tools/welding_bound.py [--part oracle|law|all]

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
    :func:`rcsmflc.runner.run`, so the plant, its limits and the IAE are the real ones.
``law``
    RC-SMFLC itself with one parameter moved toward what the oracle needs (a shorter event
    period, a larger first step), the rest shipped: welding-step's IAE, settling and TV; the
    worst graded rover phase's IAE against the tuned PI; the noisy rover's worst settling
    (sigma = 0.02 m/s, seeds 0-3); the welding family's cells that do not converge
    (``tools/against_pi.py``).

The target of issue 12 is 3 x the least-IAE PI's IAE (``tools/tune_pi.py``).  Both parts take
about a minute on one core (the oracle grid is 2646 runs of 15 s of plant time).
"""

from __future__ import annotations

import argparse
import itertools
import math
import sys
from dataclasses import dataclass

from against_pi import fmt, run_summary, welding_family_failures

from rcsmflc import scenario as scenarios
from rcsmflc import controller as controllers
from rcsmflc.controller import Controller, register
from rcsmflc.runner import discrete_plant, run

SCENARIO = "welding-step"
#: the searched grid of the oracle: step growth per event, and the switch's lead (s)
GROWTHS = (1.5, 2.0, 3.0, 4.0, 6.0, 8.0)
LEADS_S = (0.0, 0.01, 0.02, 0.03, 0.05, 0.08, 0.1)
DROPS = (0, 1, 2, 3, 4, 6, 8)
EVENT_PERIODS_S = (0.01, 0.02, 0.04)
#: first steps, as multiples of the law's own first step
FIRST_STEP_MULTIPLES = (1.0, 3.5, 10.0)


@dataclass
class OracleParams:
    """The oracle search (see the module docstring); ``u_star`` in plant-input units."""

    u_star: float = 0.0
    first_step: float = 0.1
    growth: float = 2.0
    lead_s: float = 0.05
    event_period_s: float = 0.04
    drop_samples: int = 0

    def validate(self) -> None:
        pass


@register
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
            fails = welding_family_failures(("rcsmflc",), sets)["rcsmflc"]
            out.append(f"| {key} = {value:g}{' (shipped)' if i == 0 else ''} | "
                       f"{w['iae']:.3g} / {fmt(w['settling_time_s'])} / {w['control_tv']:.3g} | "
                       f"{ratio:.2f} | {settle:.3g} | {', '.join(fails) or 'none'} |")
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--part", default="all", choices=("oracle", "law", "all"))
    a = ap.parse_args(argv)
    for name, fn in (("oracle", oracle), ("law", law)):
        if a.part in (name, "all"):
            print(fn(), end="\n\n", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
