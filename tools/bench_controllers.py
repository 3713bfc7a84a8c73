"""Cost of one controller update, and of the RC-SMFLC rule base in scikit-fuzzy and simpful.

What is measured
----------------
1. ``controllers_update_us``: one ``update(y, y_d, yd_rate, saturation)`` of every registered
   controller with its default parameters.  The measurement is a sinusoid around the
   set-point plus a little noise (fixed seed), so errors change sign, crossings and mode
   reversals happen and the branches of each law are exercised.  It is one continuous
   trajectory (controllers are not reset between blocks) and open loop, since only the
   cost matters; the set-point is fixed (``yd_rate = 0``, so the robust law's set-point
   tracking branch is not timed) and ``saturation`` is 0 (free actuator), so the
   anti-windup hold of the robust law never skips an inference.

   Event-based controllers (those that take ``event_period_s`` and did not infer on every
   call: the robust ``rcsmflc``) hold their output between events, so their default figure
   is mostly the cost of a hold.  They are also built with ``event_period_s = dt`` so that
   *every* call is an event with a fuzzy inference: ``controllers_event_update_us``.

   ``rcsmflc_event_update_us`` is that event update of the default controller ``rcsmflc``:
   one RC-SMFLC update with the inference on the same call.  ``rcsmflc_faithful_update_us``
   is the paper-faithful law, which infers on every call.  ``inferences_per_call`` (events
   counted by the controller / calls) shows that the inference really happened.

   ``rcsmflc_update_us``, issue 26's figure, is the robust law's update "mean per sample on
   welding-step, inference included": the scenario run once in closed loop (its plant, its
   law's parameters, the runner's bumpless start), the inputs of every update recorded, then
   replayed into fresh controllers built the same way, each block one whole episode
   (``welding_step_samples`` updates).  The replayed outputs must equal the run's to the last
   digit (same machine: the same law on the same samples), else the tool stops.  Events come
   at the law's own rate, so the figure holds each event's inference and every remedy's work,
   spread over the samples between.

2. The same rule base, ``IF u is U_i THEN u' is U_{i+1}`` over 7 triangular subsets of
   [0, 7] (delta = 1, centres 0.5 .. 6.5, shoulders at both ends, the top subset mapping
   onto itself), singleton input, product inference, centroid defuzzification:

   * ours: ``rcsmflc.control.fuzzy.infer_shift(u, 0, 7, 7, +1)`` (``infer_shift_us``);
   * simpful: a Sugeno ``FuzzySystem`` whose crisp consequents are the centres of U_{i+1};
     its weighted average is exactly eq. (45) (``simpful_update_us``);
   * scikit-fuzzy: ``ControlSystemSimulation`` (Mamdani, min implication, max aggregation,
     centroid; none of these is configurable there).  Its consequents are narrow
     rectangles (half the subset spacing wide) centred on the centres of U_{i+1}: clipping
     a rectangle at a degree scales its area by that degree and leaves its centroid at the
     centre, so the centroid equals the weighted average of the centres.  The rectangles'
     edges are ramps of 1e-9 (the universe holds both ends of each ramp), which bounds the
     mismatch at ~1e-9.  skfuzzy's centroid is exact for piecewise-linear sets, so only
     the universe points that shape needs are used (a finer grid would only add work to
     skfuzzy's Python centroid loop); ``skfuzzy_fine_grid_update_us`` adds a uniform grid
     of delta/100 to show the sensitivity (small: most of skfuzzy's time goes into
     rebuilding its networkx rule graph on every compute).  The textbook choice,
     triangular consequents U_{i+1}, does *not* reproduce the weighted average under
     min/max (clipped triangles have areas a(2 - a), not a):
     ``max_abs_diff_skfuzzy_triangular_consequents`` reports by how much.  skfuzzy keeps
     its default result cache (faster than ``cache=False``, which rebuilds the rule graph
     once more per call), and every timed input is distinct (asserted), so the cache never
     answers a call.

   Each library is fed a changing input (distinct values across the universe) per call:
   set the input, run the inference, read the output.  ``max_abs_diff_*`` compare each
   library with ours at test inputs on a grid of delta/16 over [-1, 8] (operating points,
   points between them and clamped points outside the universe) plus random points.

How
---
Each figure is the median over 20 blocks of (``time.process_time_ns`` over the block: the
time this process ran, so another job on the machine's cores does not lengthen a long
block more than a short one) /
calls in the block (2000 calls for our code, 500 for simpful, 100 for scikit-fuzzy), after
one untimed warm-up block, with the garbage collector off while timing.  The blocks of all
workloads run round-robin, so a change of machine load during the run hits them alike.
Python loop and call overhead is included (``call_overhead_us`` is the same loop calling
an empty function).  The ratios are library time / ours in the same run:
``skfuzzy_ratio`` and ``simpful_ratio`` divide by ``rcsmflc_update_us`` (issue 26's table:
"the same against scikit-fuzzy / simpful, same run", the same being the welding-step figure
above); ``ratios`` also gives them against the update that infers at every call
(``rcsmflc_event_update_us``, the stricter denominator), against the faithful update and
against ``infer_shift`` alone (the like-for-like inference).  ``targets`` checks issue 26's
goals: the robust law's update on welding-step at most 2 us per sample and >= 1000x / >= 25x
cheaper than scikit-fuzzy / simpful, the outputs the same to 1e-6.  ``--check`` exits 1 when
one is missed, so the change that costs speed says so.

Run from the repository root: ``python tools/bench_controllers.py [--json] [--check]``.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import gc
import io
import json
import math
import platform
import statistics
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from importlib import metadata

import numpy as np

from rcsmflc.control import base as controller
from rcsmflc.control.fuzzy import infer_shift

# Controller workload: 100 Hz loop, actuator 0..10, set-point 1 with a 2 s sinusoid on y.
DT_S = 0.01
U_MIN, U_MAX = 0.0, 10.0
Y_D = 1.0
ROUNDS = 20  # timed blocks per job

# Rule base of part 2.
N_SUBSETS = 7
LO, HI = 0.0, 7.0
DELTA = (HI - LO) / N_SUBSETS
CENTRES = [LO + (i + 0.5) * DELTA for i in range(N_SUBSETS)]
# Successor of each subset: U_i -> U_{i+1}, the top one onto itself.
NEXT = [min(i + 1, N_SUBSETS - 1) for i in range(N_SUBSETS)]

# Calls per block.  The libraries are slower by orders of magnitude: shorter blocks keep the
# run short, and the figure is per call either way.
CALLS = {"ours": 2000, "simpful": 500, "skfuzzy": 100, "skfuzzy_fine_grid": 50}


@dataclass
class Job:
    """A timed workload: ``run(block)`` makes ``calls`` calls; ``blocks[0]`` is the warm-up."""

    name: str
    run: Callable[[list], None]
    blocks: list
    calls: int
    times_ns: list = field(default_factory=list)


def run_interleaved(jobs: list[Job]) -> dict[str, float]:
    """Median us per call of every job, the jobs' timed blocks run round-robin.

    Round-robin because the machine's load drifts over the run: interleaving makes every
    job see the same conditions, so the ratios between them are consistent.
    """
    for job in jobs:
        job.run(job.blocks[0])
    gc_was_enabled = gc.isenabled()
    gc.disable()  # a collection landing in one block would only add noise
    try:
        for r in range(1, ROUNDS + 1):
            for job in jobs:
                t0 = time.process_time_ns()
                job.run(job.blocks[r])
                job.times_ns.append((time.process_time_ns() - t0) / job.calls)
    finally:
        if gc_was_enabled:
            gc.enable()
    return {job.name: statistics.median(job.times_ns) / 1000.0 for job in jobs}


def measurement_blocks(calls: int) -> list[list[float]]:
    """Consecutive blocks of one continuous measurement y(t) (warm-up block first)."""
    rng = np.random.default_rng(1)
    t = np.arange((ROUNDS + 1) * calls) * DT_S
    y = Y_D + 0.5 * np.sin(2 * math.pi * t / 2.0) + 0.02 * rng.standard_normal(t.size)
    return [y[k * calls:(k + 1) * calls].tolist() for k in range(ROUNDS + 1)]


def update_runner(ctrl) -> Callable[[list], None]:
    update = ctrl.update

    def run(block):
        for y in block:
            update(y, Y_D, 0.0, 0)

    return run


def noop_runner(block) -> None:
    """The same loop calling an empty function of the same signature (overhead)."""

    def noop(y, y_d, yd_rate, saturation):
        return 0.0

    for y in block:
        noop(y, Y_D, 0.0, 0)


def has_event_period(name: str) -> bool:
    params = controller.get(name).Params
    return dataclasses.is_dataclass(params) and any(
        f.name == "event_period_s" for f in dataclasses.fields(params))


def events_per_call(name: str, params: dict, block: list[float]) -> float:
    ctrl = controller.make(name, params, DT_S, U_MIN, U_MAX)
    update_runner(ctrl)(block)
    return ctrl.events / len(block)


def controller_jobs() -> tuple[list[Job], dict, dict]:
    """Jobs for every controller (and event variant), their instances, build errors."""
    blocks = measurement_blocks(CALLS["ours"])
    jobs, instances, errors = [], {}, {}
    for name in controller.names():
        variants = [("ctrl:" + name, dict(controller.get(name).REQUIRED_EXAMPLE))]
        try:
            # Event-based: takes an event period and does not act on every call (the
            # faithful law shares the parameter class but ignores event_period_s).
            if has_event_period(name) and events_per_call(name, {}, blocks[0]) < 1.0:
                variants.append(("event:" + name, {"event_period_s": DT_S}))
            for key, params in variants:
                ctrl = controller.make(name, params, DT_S, U_MIN, U_MAX)
                instances[key] = ctrl
                jobs.append(Job(key, update_runner(ctrl), blocks, CALLS["ours"]))
        except Exception as exc:  # report, do not hide, a controller that cannot be built
            errors[name] = f"{type(exc).__name__}: {exc}"
    jobs.append(Job("call_overhead", noop_runner, blocks, CALLS["ours"]))
    return jobs, instances, errors


def welding_step_job() -> tuple[Job, int]:
    """The robust law's update on welding-step's own samples (module docstring, 1.), and the
    samples per episode."""
    from rcsmflc.runs import laws
    from rcsmflc.runs.runner import (
        discrete_controller,
        discrete_plant,
        phase_reference,
        reference_rate,
    )

    scn = laws.load("welding-step", [], "rcsmflc", None)
    ref, phases, dt = phase_reference(scn)
    rate = reference_rate(scn, ref, phases, dt)
    plant = discrete_plant(scn)

    def make():
        return discrete_controller(scn, plant, dt)

    ctl = make()
    obs = plant.reset(scn.seed)
    inputs, outputs = [], []
    for k in range(len(ref)):
        args = (obs.y, float(ref[k]), float(rate[k]), plant.saturation)
        u = ctl.update(*args)
        inputs.append(args)
        outputs.append(u)
        obs = plant.step(u)
    replay = make()
    if [replay.update(*a) for a in inputs] != outputs:
        raise SystemExit("bench_controllers: welding-step's replay is not the run's law")
    # a fresh controller per block, built before the timing: every block is the episode
    ctls = [make() for _ in range(ROUNDS + 1)]
    blocks = list(range(ROUNDS + 1))

    def run(block):
        update = ctls[block].update
        for y, y_d, yd_rate, sat in inputs:
            update(y, y_d, yd_rate, sat)

    return Job("welding:rcsmflc", run, blocks, len(inputs)), len(inputs)


# -- the rule base in the libraries -----------------------------------------------------------
def library_inputs(calls: int) -> list[list[float]]:
    """Blocks of distinct controller values sweeping the universe, shoulders included."""
    rng = np.random.default_rng(2)
    k = np.arange((ROUNDS + 1) * calls)
    # ~17 calls per sweep: every block, however short, covers the whole universe.
    u = 3.5 + 3.45 * np.sin(0.37 * k) + 0.01 * rng.standard_normal(k.size)
    return [u[i * calls:(i + 1) * calls].tolist() for i in range(ROUNDS + 1)]


def test_inputs() -> list[float]:
    grid = np.arange(LO - 1.0, HI + 1.0 + 1e-12, DELTA / 16)
    rand = np.random.default_rng(3).uniform(LO, HI, 200)
    return [float(x) for x in np.concatenate([grid, rand])]


def ours(u: float) -> float:
    return infer_shift(u, LO, HI, N_SUBSETS, +1)


def build_skfuzzy(fine_grid: bool = False, triangular_consequents: bool = False):
    """scikit-fuzzy ControlSystemSimulation of the rule base; returns ``infer(u)``."""
    import skfuzzy as fuzz
    from skfuzzy import control as ctrl

    # Antecedent grid holds every centre, so the interpolated triangles are exact.
    x_in = np.linspace(LO, HI, 20 * N_SUBSETS + 1)
    ant = ctrl.Antecedent(x_in, "u")
    for i, c in enumerate(CENTRES):
        if i == 0:  # shoulder: degree 1 below the first centre, as in rcsmflc.control.fuzzy
            abcd = [LO - 1, LO - 1, c, CENTRES[1]]
        elif i == N_SUBSETS - 1:
            abcd = [CENTRES[i - 1], c, HI + 1, HI + 1]
        else:
            abcd = [CENTRES[i - 1], c, c, CENTRES[i + 1]]
        ant[f"U{i}"] = fuzz.trapmf(x_in, abcd)

    half, ramp = 0.25 * DELTA, 1e-9 * DELTA
    pts = {LO - DELTA, HI + DELTA}
    if fine_grid or triangular_consequents:
        pts.update(np.round(np.arange(LO - DELTA, HI + DELTA + 1e-12, DELTA / 100), 12))
    if not triangular_consequents:
        for c in CENTRES:
            pts.update([c - half - ramp, c - half, c + half, c + half + ramp])
    x_out = np.array(sorted(pts))
    con = ctrl.Consequent(x_out, "v", defuzzify_method="centroid")
    for i, c in enumerate(CENTRES):
        if triangular_consequents:
            con[f"U{i}"] = fuzz.trimf(x_out, [c - DELTA, c, c + DELTA])
        else:
            con[f"U{i}"] = ((x_out >= c - half) & (x_out <= c + half)).astype(float)
    rules = [ctrl.Rule(ant[f"U{i}"], con[f"U{NEXT[i]}"]) for i in range(N_SUBSETS)]
    sim = ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules), cache=True)

    def infer(u):
        sim.input["u"] = u
        sim.compute()
        return sim.output["v"]

    return infer


def build_simpful():
    """simpful Sugeno FuzzySystem of the rule base; returns ``infer(u)``."""
    import simpful as sf

    fs = sf.FuzzySystem(show_banner=False, verbose=False)
    sets = []
    for i, c in enumerate(CENTRES):
        if i == 0:  # trapezoid with a == b: degree 1 for every x below c (shoulder)
            sets.append(sf.TrapezoidFuzzySet(c, c, c, CENTRES[1], term="U0"))
        elif i == N_SUBSETS - 1:
            sets.append(sf.TrapezoidFuzzySet(CENTRES[i - 1], c, c, c, term=f"U{i}"))
        else:
            sets.append(sf.TriangleFuzzySet(CENTRES[i - 1], c, CENTRES[i + 1], term=f"U{i}"))
    fs.add_linguistic_variable("u", sf.LinguisticVariable(sets, universe_of_discourse=[LO, HI]))
    for i in range(N_SUBSETS):
        fs.set_crisp_output_value(f"V{i}", CENTRES[NEXT[i]])
    fs.add_rules([f"IF (u IS U{i}) THEN (v IS V{i})" for i in range(N_SUBSETS)])

    def infer(u):
        fs.set_variable("u", u)
        return fs.Sugeno_inference(["v"])["v"]

    return infer


def max_abs_diff(infer, xs: list[float]) -> float:
    return max(abs(float(infer(x)) - ours(x)) for x in xs)


def infer_job(name: str, infer, calls: int) -> Job:
    blocks = library_inputs(calls)
    # skfuzzy caches results by input value: with every input new, no call is a lookup.
    flat = [u for block in blocks for u in block]
    assert len(set(flat)) == len(flat), "timing inputs must be distinct"

    def run(block):
        for u in block:
            infer(u)

    return Job(name, run, blocks, calls)


def library_jobs() -> tuple[list[Job], dict]:
    """Timing jobs for ours and the libraries, and the output agreement figures."""
    xs = test_inputs()
    agree = {"n_test_points": len(xs)}
    agree["max_abs_diff_skfuzzy"] = max_abs_diff(build_skfuzzy(), xs)
    agree["max_abs_diff_skfuzzy_fine_grid"] = max_abs_diff(build_skfuzzy(fine_grid=True), xs)
    agree["max_abs_diff_skfuzzy_triangular_consequents"] = max_abs_diff(
        build_skfuzzy(triangular_consequents=True), xs)
    agree["max_abs_diff_simpful"] = max_abs_diff(build_simpful(), xs)
    # Fresh instances for timing, so skfuzzy's result cache holds no test input.
    jobs = [
        infer_job("infer_shift", ours, CALLS["ours"]),
        infer_job("simpful", build_simpful(), CALLS["simpful"]),
        infer_job("skfuzzy", build_skfuzzy(), CALLS["skfuzzy"]),
        infer_job("skfuzzy_fine_grid", build_skfuzzy(fine_grid=True),
                  CALLS["skfuzzy_fine_grid"]),
    ]
    return jobs, agree


def _version(dist: str) -> str | None:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return None


def run() -> dict:
    # simpful prints a model-type notice on stdout; --json must print one object only.
    with contextlib.redirect_stdout(io.StringIO()):
        c_jobs, instances, errors = controller_jobs()
        w_job, w_samples = welding_step_job()
        l_jobs, agree = library_jobs()
        us = run_interleaved(c_jobs + [w_job] + l_jobs)
    n_calls = ROUNDS + 1  # blocks run per job, warm-up included
    ours_us = us["welding:rcsmflc"]
    event_us = us["event:rcsmflc"]
    faithful_us = us["ctrl:rcsmflc-faithful"]
    res = {
        "rcsmflc_update_us": ours_us,
        "welding_step_samples": w_samples,
        "rcsmflc_event_update_us": event_us,
        "rcsmflc_faithful_update_us": faithful_us,
        "infer_shift_us": us["infer_shift"],
        "skfuzzy_update_us": us["skfuzzy"],
        "simpful_update_us": us["simpful"],
        "skfuzzy_ratio": us["skfuzzy"] / ours_us,
        "simpful_ratio": us["simpful"] / ours_us,
        "max_abs_diff_skfuzzy": agree["max_abs_diff_skfuzzy"],
        "max_abs_diff_simpful": agree["max_abs_diff_simpful"],
        "ratios": {
            "skfuzzy_vs_event_update": us["skfuzzy"] / event_us,
            "simpful_vs_event_update": us["simpful"] / event_us,
            "skfuzzy_vs_faithful_update": us["skfuzzy"] / faithful_us,
            "simpful_vs_faithful_update": us["simpful"] / faithful_us,
            "skfuzzy_vs_infer_shift": us["skfuzzy"] / us["infer_shift"],
            "simpful_vs_infer_shift": us["simpful"] / us["infer_shift"],
        },
        "skfuzzy_fine_grid_update_us": us["skfuzzy_fine_grid"],
        "max_abs_diff_skfuzzy_fine_grid": agree["max_abs_diff_skfuzzy_fine_grid"],
        "max_abs_diff_skfuzzy_triangular_consequents":
            agree["max_abs_diff_skfuzzy_triangular_consequents"],
        "n_test_points": agree["n_test_points"],
        "controllers_update_us": {k[5:]: v for k, v in us.items() if k.startswith("ctrl:")},
        "controllers_event_update_us": {k[6:]: v for k, v in us.items()
                                        if k.startswith("event:")},
        # Events the controller counted / calls made: 1.0 = an inference on every call.
        "inferences_per_call": {
            k[5:] if k.startswith("ctrl:") else k[6:] + "@event_period_s=dt":
                c.events / (n_calls * CALLS["ours"])
            for k, c in instances.items() if "rcsmflc" in k},
        "call_overhead_us": us["call_overhead"],
    }
    res["targets"] = {
        # issue 26's goals
        "rcsmflc_update_le_2us": ours_us <= 2.0,
        "skfuzzy_ratio_ge_1000": res["skfuzzy_ratio"] >= 1000.0,
        "simpful_ratio_ge_25": res["simpful_ratio"] >= 25.0,
        "outputs_match_1e-6": max(res["max_abs_diff_skfuzzy"],
                                  res["max_abs_diff_simpful"]) <= 1e-6,
    }
    if errors:
        res["errors"] = errors
    res["setup"] = {
        "dt_s": DT_S, "u_limits": [U_MIN, U_MAX], "calls_per_block": CALLS,
        "timed_blocks_per_job": ROUNDS, "interleaved": True,
        "python": platform.python_version(), "machine": platform.machine(),
        "versions": {d: _version(d) for d in ("numpy", "scikit-fuzzy", "simpful")},
    }
    return res


def print_table(r: dict) -> None:
    print("Controller update (median us per call, default parameters)")
    for name, us in r["controllers_update_us"].items():
        ev = r["controllers_event_update_us"].get(name)
        extra = f"   every call an event: {ev:7.2f}" if ev is not None else ""
        print(f"  {name:<18} {us:8.2f}{extra}")
    print(f"  (loop + empty call overhead {r['call_overhead_us']:.2f} us, included above)")
    print("  inferences per call: " + ", ".join(
        f"{k} {v:.3f}" for k, v in r["inferences_per_call"].items()))
    for label, err in r.get("errors", {}).items():
        print(f"  {label}: not built ({err})")
    print()
    print("Rule base U_i -> U_{i+1}, 7 triangular subsets of [0, 7] (us per inference)")
    print(f"  {'rcsmflc infer_shift':<34} {r['infer_shift_us']:10.2f}")
    print(f"  {'simpful Sugeno':<34} {r['simpful_update_us']:10.2f}"
          f"   max|diff| {r['max_abs_diff_simpful']:.2e}")
    print(f"  {'scikit-fuzzy (rectangle conseq.)':<34} {r['skfuzzy_update_us']:10.2f}"
          f"   max|diff| {r['max_abs_diff_skfuzzy']:.2e}")
    print(f"  {'scikit-fuzzy + delta/100 grid':<34} {r['skfuzzy_fine_grid_update_us']:10.2f}"
          f"   max|diff| {r['max_abs_diff_skfuzzy_fine_grid']:.2e}")
    print(f"  {'scikit-fuzzy triangular conseq.':<34} {'':10}"
          f"   max|diff| {r['max_abs_diff_skfuzzy_triangular_consequents']:.2e} (not used)")
    print(f"  ({r['n_test_points']} test inputs)")
    print()
    print(f"RC-SMFLC update on welding-step, mean per sample, inference included: "
          f"{r['rcsmflc_update_us']:.2f} us ({r['welding_step_samples']} samples an episode); "
          f"every call an event {r['rcsmflc_event_update_us']:.2f} us; faithful "
          f"{r['rcsmflc_faithful_update_us']:.2f} us")
    q = r["ratios"]
    print(f"  scikit-fuzzy / ours: {r['skfuzzy_ratio']:9.0f}x  (vs every call an event "
          f"{q['skfuzzy_vs_event_update']:.0f}x, vs faithful "
          f"{q['skfuzzy_vs_faithful_update']:.0f}x, "
          f"vs infer_shift {q['skfuzzy_vs_infer_shift']:.0f}x)")
    print(f"  simpful / ours:      {r['simpful_ratio']:9.1f}x  (vs every call an event "
          f"{q['simpful_vs_event_update']:.1f}x, vs faithful "
          f"{q['simpful_vs_faithful_update']:.1f}x, "
          f"vs infer_shift {q['simpful_vs_infer_shift']:.1f}x)")
    print("  targets: " + ", ".join(f"{k} {'met' if v else 'MISSED'}"
                                    for k, v in r["targets"].items()))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--check", action="store_true",
                    help="exit 1 when a target is missed (a guard for the next change)")
    args = ap.parse_args(argv)
    r = run()
    if args.json:
        json.dump(r, sys.stdout)
        sys.stdout.write("\n")
    else:
        print_table(r)
    missed = [k for k, v in r["targets"].items() if not v]
    if args.check and missed:
        print(f"bench_controllers: missed {', '.join(missed)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
