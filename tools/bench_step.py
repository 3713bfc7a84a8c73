"""The rover's per-step budget: microseconds per part of one physics step of a scenario.

    python tools/bench_step.py [--scenario rover-uphill] [--repeats 5] [--json]
                               [--kernel python|numba] [--check]

The scenario runs once through the stepping loop ``rcsmflc run`` drives
(:class:`rcsmflc.runs.rover_run.RoverLoop`); then each part of its step is timed alone,
replaying the inputs the run recorded, so each part does the same work it did in the run
(the replayed speed loop's output is checked against the run's: the replay is the run's own
law):

``physics``
    ``mujoco.mj_step`` on the scenario's compiled model, fed the run's wheel torques;
``hybrid_pd_ff``
    the hybrid law (eqs. 52-55) around its adaptive term: the PD, the feedforward, the clip
    (the hybrid replayed, less its adaptive term replayed alone);
``adaptive_between_events`` / ``adaptive_at_events``
    the adaptive term (RC-SMFLC by default) on the samples where it only sums and ramps,
    and on those where it acts (an event), each per call; ``adaptive`` is its mean per step
    (the term replayed alone), the split from each call timed;
``heading``
    the heading loop per call and per step (it runs every few steps);
``plant_io``
    the plant's own work per step beyond ``mj_step``: the torque write, the sensor reads,
    the fault checks (``RoverPlant.step`` less the physics);
``trace``
    the per-step append of the trace's row and the event check;
``loop_rest``
    what the run's loop costs beyond the parts: the set-point, the branches, the pose
    sampling (the run's step less the sum of the parts).

With numba installed the run is timed on both stepping paths in each round, the Python loop and
the compiled kernel (``RCSMFLC_KERNEL=numba``, :mod:`rcsmflc.runs.kernel`): the kernel's run
step against the same physics is its overhead (``numba_overhead_us``); the parts are the
Python loop's (the kernel does the same work in compiled code, its laws' events in Python).
``--kernel`` times one path; ``--check`` exits 1 when the best path's overhead is over the
goal (issue 26: 1.9 us a step) and names the path.

Every figure is the median over ``repeats`` rounds of process time (the time this process ran:
a second job on the machine's cores lengthens it less than wall time, but still some, through
the caches it shares), cyclic GC off in every loop as in the run's; comparable within one run
of the tool (the ratios), not across machines.  The per-call figures of the adaptive term are
wall time (``perf_counter`` around each call).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import mujoco
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # run from a checkout too
sys.path.insert(0, str(Path(__file__).resolve().parent))  # bench_rover beside it

import bench_rover  # noqa: E402

from rcsmflc.runs import laws  # noqa: E402
from rcsmflc.runs.rover_run import (  # noqa: E402
    RoverLoop,
    build_heading,
    build_hybrid,
    build_plant,
)
from rcsmflc.runs.trace import Recorder, no_gc  # noqa: E402

PARTS = ("physics", "hybrid_pd_ff", "adaptive", "heading", "plant_io", "trace", "loop_rest")
#: the goal for the run's step over the physics, us (issue 26)
OVERHEAD_GOAL_US = 1.9


def _timed(fn) -> float:
    """Process time of ``fn()`` (the time this process ran: other jobs on the machine's cores
    do not count), cyclic GC off as in the run's loop."""
    with no_gc():
        t0 = time.process_time()
        fn()
        return time.process_time() - t0


def _loop_s(n: int, *columns: list) -> float:
    """A replay loop's own cost: iterating and reading its inputs, taken off each part."""
    def loop():
        for k in range(n):
            for c in columns:
                c[k]
    return _timed(loop)


def timed_run(scn, kernel: bool, steps: int | None = None):
    """rcsmflc run's stepping loop (RoverLoop, as run_rover drives it) on one path, timed
    alone (``steps``: that many, else to the end); its ``wall_s`` is the process time, s."""
    loop = RoverLoop.build(scn, kernel=kernel)
    loop.wall_s = _timed(lambda: loop.advance(loop.max_steps if steps is None else steps))
    return loop


def measure(scenario: str, modes: list[str]) -> dict:
    """One round: the run on each path, then each part replayed; seconds per step (per call
    where named)."""
    scn = laws.load(scenario)
    runs = {m: timed_run(scn, m == "numba") for m in modes}
    loop = runs["python" if "python" in modes else "numba"]
    res = loop.finish(scn, loop.hyb, None)
    n = res.summary["steps"]
    step_s = res.summary["wall_time_s"] / n
    path_step_s = {m: r.wall_s / r.k for m, r in runs.items()}
    tr = res.trace
    # row k of the trace is the state after step k; the laws at step k saw row k - 1's
    y = [build_plant(scn).reset(scn.seed).y] + tr.y.tolist()[:-1]
    u_run = tr.u
    t_s = tr.t_s
    ramp_s, v_target = scn.speed.ramp_s, scn.speed.target_mps
    v_d = np.where(t_s < ramp_s, v_target / ramp_s * t_s, v_target).tolist()
    a_d = np.where(t_s < ramp_s, v_target / ramp_s, 0.0).tolist()
    torques = tr.extra["torque_nm"]

    # physics: mj_step on the scenario's model, fed the run's torques (the same contacts)
    plant = build_plant(scn)
    plant.reset(scn.seed)
    model, data = plant.model, plant.data
    tau = torques.reshape(n, -1) if torques.ndim > 1 else np.repeat(torques[:, None],
                                                                      data.ctrl.size, 1)

    def physics():
        ctrl, step = data.ctrl, mujoco.mj_step
        for k in range(n):
            ctrl[:] = tau[k]
            step(model, data)

    physics_s = (_timed(physics) - _loop_s(n, tau)) / n

    # the speed loop replayed: the hybrid with its adaptive term, then the term alone
    plant2 = build_plant(scn)
    hyb = build_hybrid(scn, plant2)
    out = []

    def hybrid():
        upd, add = hyb.update, out.append
        for k in range(n):
            add(upd(y[k], v_d[k], a_d[k]))

    hybrid_s = (_timed(hybrid) - _loop_s(n, y, v_d, a_d)) / n
    same = bool(np.array_equal(np.asarray(out), u_run))
    sat = [0] * n

    def adaptive_plain():
        c = build_hybrid(scn, build_plant(scn)).adaptive
        upd = c.update
        t0 = time.process_time()
        for k in range(n):
            upd(y[k], v_d[k], 0.0, sat[k])
        return time.process_time() - t0

    with no_gc():
        adaptive_s = (adaptive_plain() - _loop_s(n, y, v_d, sat)) / n
    # the split between events and at them: each call timed (wall clock), the two means
    # scaled so that their mix is the process-time mean above
    ctl = build_hybrid(scn, build_plant(scn)).adaptive
    per_call = []
    events_before = []

    def adaptive():
        upd, pc, ev = ctl.update, time.perf_counter, events_before.append
        for k in range(n):
            ev(ctl.events)
            t0 = pc()
            upd(y[k], v_d[k], 0.0, sat[k])
            per_call.append(pc() - t0)

    _timed(adaptive)
    timer = _timed(lambda: [time.perf_counter() - time.perf_counter() for _ in range(n)]) / n
    calls = np.maximum(np.asarray(per_call) - timer / 2, 0.0)
    calls *= adaptive_s / max(float(np.mean(calls)), 1e-12)
    ev = np.asarray(events_before)
    acted = np.diff(np.append(ev, ctl.events)) != 0
    between_us = float(np.mean(calls[~acted])) * 1e6 if (~acted).any() else 0.0
    at_us = float(np.mean(calls[acted])) * 1e6 if acted.any() else 0.0

    # the heading loop at its rate, fed the inputs it saw in the run
    heading_call_s = heading_s = 0.0
    heading, every = build_heading(scn, build_plant(scn))
    if heading is not None:
        ht = tr.extra["heading"]
        h = ht.extra
        lat, psi, r = h["lateral_m"].tolist(), h["heading_rad"].tolist(), ht.y.tolist()
        ks = h["step"].tolist()
        hy = [y[max(0, k - 1)] for k in ks]

        def heading_loop():
            upd = heading.update
            for i in range(len(ks)):
                upd(lat[i], psi[i], r[i], hy[i])

        heading_call_s = ((_timed(heading_loop) - _loop_s(len(ks), lat, psi, r, hy))
                          / max(1, len(ks)))
        heading_s = heading_call_s * len(ks) / n

    # the plant's own work: its step with the run's forces, less the physics
    plant3 = build_plant(scn)
    plant3.reset(scn.seed)
    forces = u_run.tolist()

    def plant_step():
        step = plant3.step
        for k in range(min(n, len(forces))):
            step(forces[k], 0.0)

    try:
        plant_io_s = (_timed(plant_step) - _loop_s(n, forces)) / n - physics_s
    except Exception:  # a replay without the heading loop can drift off a side slope
        plant_io_s = float("nan")

    # the trace's per-step append and event check
    rec = Recorder(ctl, ("f_pd_n", "f_rc_n", "x_m"))

    def trace():
        add, last = rec.rows.append, rec.last_events
        for k in range(n):
            add((y[k], y[k], forces[k], 0.0, 0.0, 0.0))
            if ctl.events != last:
                last = ctl.events

    trace_s = (_timed(trace) - _loop_s(n, y, forces)) / n
    hybrid_pd_ff_s = hybrid_s - adaptive_s
    parts = {"physics": physics_s, "hybrid_pd_ff": hybrid_pd_ff_s, "adaptive": adaptive_s,
             "heading": heading_s, "plant_io": plant_io_s, "trace": trace_s}
    parts["loop_rest"] = step_s - sum(parts.values())
    paths = {f"{m}_run_step_us": s * 1e6 for m, s in path_step_s.items()}
    return {"steps": n, "run_step_us": step_s * 1e6, **paths,
            **{f"{k}_us": v * 1e6 for k, v in parts.items()},
            "adaptive_between_events_us": between_us, "adaptive_at_events_us": at_us,
            "event_fraction": float(np.mean(acted)), "heading_call_us": heading_call_s * 1e6,
            "heading_every_steps": every, "replay_is_the_run": same}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenario", default="rover-uphill")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--json", action="store_true")
    bench_rover.add_kernel_options(ap, f"exit 1 when the best path's overhead over the physics "
                                       f"is above {OVERHEAD_GOAL_US} us a step")
    args = ap.parse_args(argv)
    modes = bench_rover.kernels(args.kernel)
    if "numba" in modes:
        bench_rover.use_kernel("numba")
        # the kernel's compilation (or its cache's load) and first call, not counted
        timed_run(laws.load(args.scenario), True, 100)
    rounds = [measure(args.scenario, modes) for _ in range(args.repeats)]
    keys = [k for k, v in rounds[0].items() if isinstance(v, float) and not isinstance(v, bool)]
    out = {"scenario": args.scenario, "repeats": args.repeats, "steps": rounds[0]["steps"],
           "replay_is_the_run": all(r["replay_is_the_run"] for r in rounds),
           "heading_every_steps": rounds[0]["heading_every_steps"]}
    out.update({k: statistics.median(r[k] for r in rounds) for k in keys})
    overhead = out["run_step_us"] - out["physics_us"]
    out["overhead_us"] = overhead
    out["ratio"] = out["physics_us"] / out["run_step_us"]
    for m in modes:  # each path's median run against the median physics, as the table's
        out[f"{m}_overhead_us"] = out[f"{m}_run_step_us"] - out["physics_us"]
    best = min(modes, key=lambda m: out[f"{m}_overhead_us"])
    out["best_path"] = best
    out["best_overhead_us"] = out[f"{best}_overhead_us"]
    failed = args.check and out["best_overhead_us"] > OVERHEAD_GOAL_US
    if args.json:
        print(json.dumps(out))
    else:
        print(f"{args.scenario}: {out['steps']} steps, median of {args.repeats} rounds "
              f"(replay is the run: {out['replay_is_the_run']})")
        print(f"  {'part (the Python loop)':<28}{'us/step':>9}")
        for p in PARTS:
            print(f"  {p:<28}{out[p + '_us']:9.2f}")
        print(f"  {'= the run, per step':<28}{out['run_step_us']:9.2f}")
        print(f"  overhead over physics {overhead:.2f} us/step; physics / run {out['ratio']:.3f}")
        print(f"  adaptive term per call: {out['adaptive_between_events_us']:.2f} us between "
              f"events, {out['adaptive_at_events_us']:.2f} us at an event "
              f"({100 * out['event_fraction']:.1f} % of steps)")
        if out["heading_every_steps"] and out["heading_call_us"]:
            print(f"  heading loop: {out['heading_call_us']:.2f} us per call, every "
                  f"{out['heading_every_steps']} steps")
        for m in modes:
            print(f"  path {m}: the run {out[f'{m}_run_step_us']:.2f} us/step, overhead over "
                  f"physics {out[f'{m}_overhead_us']:.2f} us/step")
    if args.check:
        verdict = "above" if failed else "within"
        print(f"bench_step: overhead {out['best_overhead_us']:.2f} us/step on the {best} path, "
              f"{verdict} the goal {OVERHEAD_GOAL_US} us", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
