"""The RC-SMFLC laws against the tuned PI: the gap on the nominal plants, and plant families.

    python tools/against_pi.py [--part gap|welding-family|ramp-family|fixed-pi|rover-family|all]
                               [--seeds N]

Prints Markdown tables (the ones in ``docs/results.md``), every figure from a full run through
:func:`rcsmflc.runs.runner.run` with the shipped settings: the RC-SMFLC laws with their defaults,
the PI with the scenario's tuning (rover: critical damping from the nominal robot, resolved
at run time; welding: the least-IAE gains of ``tools/tune_pi.py``).  Nothing is tuned per
row.

``gap``
    per graded phase of rover-uphill/-downhill: IAE, settling, control TV, final |e| and the
    ratios to the PI; the noisy rover (sigma = 0.02 m/s, seeds 0..N-1); rover-rolling's RMS
    error after 5 s; the welding scenarios.
``welding-family``
    the welding model behind ``plant = "lti"`` with its gain x 0.1 .. 30, its slow pole at
    0.90 / 0.96 / 0.99 (DC gain kept), a pure delay of 0 / 3 / 10 samples; the set-point step
    of welding-step.  Where the gain is below 1 the torch limit is widened to three times the
    power the step needs (the nominal 10 kW could not reach it): said in the table.
``ramp-family``
    the same plants on welding-ramp-up's and welding-ramp-down's set-points: does each law
    track the ramp (SPEC §5: final |e| of the ramp within 1 % of its span) and settle the
    hold after it.
``fixed-pi``
    the PI a control engineer would tune for the whole welding family rather than for its
    nominal plant: over a 41 x 41 log grid of (kp, ki), the gains that fail the fewest of the
    12 step cells, and of all 36 (steps and both ramps), and among those the least
    welding-step IAE; each such PI's welding-step figures and the cells it still fails,
    beside the nominal least-IAE PI's and RC-SMFLC's; and the integral gains with which a PI
    tracks the low-gain ramp and settles the high-gain step.  About 10 min.
``rover-family``
    payloads 0 / 50 / 100 % of the robot's mass (unknown to both laws: the PI keeps the
    nominal m_eff), the shipped robots, grades +15 % and -15 % after the flat.

A run converges when every phase ends settled inside its band (the run's ``converged``).
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
from pathlib import Path

import numpy as np
import tune_pi

from rcsmflc.plants.base import PlantFault
from rcsmflc.plants.welding import DEN, NUM
from rcsmflc.runs import laws
from rcsmflc.runs import scenario as scenarios
from rcsmflc.runs.runner import run

RC_LAWS = ("rcsmflc",)
ALL = RC_LAWS + ("pid",)


def run_summary(name: str, sets: list[str], controller: str, seed: int | None = None) -> dict | str:
    """The JSON summary of one run, or the first line of why it could not run or failed."""
    try:
        return run(scenarios.load(name, sets, controller, seed)).summary
    except (PlantFault, FloatingPointError, scenarios.ConfigError) as exc:
        return str(exc).splitlines()[0]


def fmt(x, d=3) -> str:
    """A figure for a table: ``d`` significant digits, "-" for None."""
    return "-" if x is None else (f"{x:.{d}g}" if isinstance(x, float) else str(x))


def _ratio(a: float, b: float) -> str:
    """a / b, or "-" where the PI's figure is nil (a plant held at rest: nothing to compare)."""
    return "-" if b < 1e-9 else f"{a / b:.2f}"


def gap(seeds: int) -> str:
    out = ["### Graded phases against the tuned PI (rover) and the welding scenarios", "",
           "| scenario / phase | law | IAE | ×PI | settling s | PI settling s | TV | ×PI | final \\|e\\| |",
           "|---|---|---|---|---|---|---|---|---|"]
    for name in ("rover-uphill", "rover-downhill", "welding-step", "welding-ramp-up",
                 "welding-ramp-down"):
        pi = run_summary(name, [], "pid")
        graded = name.startswith("rover")
        for law in RC_LAWS:
            s = run_summary(name, [], law)
            if isinstance(s, str) or isinstance(pi, str):
                out.append(f"| {name} | {law} | failed: {s if isinstance(s, str) else pi} |")
                continue
            phases = list(zip(s["phases"], pi["phases"]))[1 if graded else 0:]
            for a, b in phases:
                out.append(
                    f"| {name} / {a['name']} | {law} | {a['iae']:.3g} | "
                    f"{_ratio(a['iae'], b['iae'])} | {fmt(a['settling_time_s'])} | "
                    f"{fmt(b['settling_time_s'])} | {a['control_tv']:.3g} | "
                    f"{_ratio(a['control_tv'], b['control_tv'])} | {a['final_abs_error']:.3g} |")
    out += ["", f"### Rover with speed noise sigma = 0.02 m/s, seeds 0-{seeds - 1}: worst graded phase",
            "", "| law | worst settling s | worst final \\|e\\| m/s | runs converged |",
            "|---|---|---|---|"]
    for law in ALL:
        worst_st, worst_f, conv, n = 0.0, 0.0, 0, 0
        for name in ("rover-uphill", "rover-downhill"):
            for seed in range(seeds):
                s = run_summary(name, ["noise.velocity_std=0.02"], law, seed)
                n += 1
                if isinstance(s, str):
                    worst_st = math.inf
                    continue
                conv += bool(s["converged"])
                for p in s["phases"][1:]:
                    st = p["settling_time_s"]
                    worst_st = max(worst_st, math.inf if st is None else st)
                    worst_f = max(worst_f, p["final_abs_error"])
        out.append(f"| {law} | {worst_st:.3g} | {worst_f:.3g} | {conv}/{n} |")
    out += ["", "### rover-rolling: RMS speed error after 5 s", "",
            "| seed | " + " | ".join(ALL) + " | worst ×PI |", "|---" * (len(ALL) + 2) + "|"]
    for seed in range(5):
        vals = {law: run_summary("rover-rolling", [], law, seed) for law in ALL}
        rms = {k: (v if isinstance(v, str) else v["rms_error_after_5s"]) for k, v in vals.items()}
        ratio = max(rms[k] / rms["pid"] for k in RC_LAWS
                    if not isinstance(rms[k], str) and not isinstance(rms["pid"], str))
        out.append(f"| {seed} | " + " | ".join(fmt(rms[k]) for k in ALL) + f" | {ratio:.2f} |")
    return "\n".join(out)


def _lti_file(tmp: Path, tag: str, num, den, u_max: float, base: str = "welding-step") -> str:
    """``base``'s set-points, start, band and PI gains (a welding scenario) behind
    ``plant = "lti"`` with other coefficients (a scenario is data: written as a file, run
    like any other)."""
    ws = scenarios.load(base)
    pid = laws.params_of(ws, "pid")
    phases = ", ".join(f'{{ name = "{ph.name}", duration_s = {ph.duration_s!r}, '
                       + ("" if ph.start is None else f"start = {ph.start!r}, ")
                       + f"end = {ph.end!r} }}" for ph in ws.phases)
    text = (f'description = "welding family: {tag}"\nplant = "lti"\n'
            f"phases = [{phases}]\n\n[lti]\nsample_period_s = {ws.welding.sample_period_s!r}\n"
            f"u_min = 0.0\nu_max = {u_max!r}\ny0 = {ws.welding.y0!r}\nnum = {list(num)!r}\n"
            f"den = {list(den)!r}\n\n[controller]\nname = \"rcsmflc\"\n\n[controller.pid]\n"
            + "".join(f"{k} = {v!r}\n" for k, v in pid.items())
            + f"\n[metrics]\nband_rel = {ws.metrics.band_rel!r}\n")
    path = tmp / f"family-{len(list(tmp.iterdir()))}.toml"
    path.write_text(text.replace("'", '"'))
    return str(path)


def welding_family_cells() -> list[tuple[str, list, tuple, float]]:
    """The family's plants: (label, num, den, u_max) of the welding model with one change."""
    dc = sum(NUM) / sum(DEN)
    u_star = 50.0 / dc
    cells = []
    for g in (0.1, 0.3, 1.0, 3.0, 10.0, 30.0):
        u_max = max(10.0, 3.0 * u_star / g)
        cells.append((f"gain ×{g:g}" + ("" if u_max == 10.0 else f" (u_max {u_max:.3g} kW)"),
                      [c * g for c in NUM], DEN, u_max))
    for pole in (0.90, 0.96, 0.99):
        den = (1.0, -(pole + 0.63), pole * 0.63)
        k = (1 - pole) / (1 - 0.96)  # the same DC gain
        cells.append((f"slow pole {pole:g}", [c * k for c in NUM], den, 10.0))
    for d in (0, 3, 10):
        cells.append((f"delay {d} samples", [0.0] * d + list(NUM), DEN, 10.0))
    return cells


def welding_family_runs(laws, sets: list[str] | None = None,
                        base: str = "welding-step") -> list[tuple[str, dict]]:
    """Each family plant run with each law on ``base``'s set-points:
    ``[(label, {law: summary or error line})]``."""
    out = []
    with tempfile.TemporaryDirectory() as td:
        tmp = Path(td)
        for tag, num, den, u_max in welding_family_cells():
            path = _lti_file(tmp, tag, num, den, u_max, base)
            out.append((tag, {law: run_summary(path, list(sets or []), law) for law in laws}))
    return out


def _converged(s: dict) -> str:
    return "yes" if s["converged"] else "**no**"


def _family_rows(runs_by_plant, cell) -> list[str]:
    """Table rows: per plant, each law's ``cell(summary)``, or why it could not run."""
    return ["| " + " | ".join([tag] + [f"failed: {s}" if isinstance(s, str) else cell(s)
                                       for s in (runs[law] for law in ALL)]) + " |"
            for tag, runs in runs_by_plant]


def welding_family() -> str:
    def cell(s: dict) -> str:
        p = s["phases"][0]
        return f"{_converged(s)} / {fmt(p['settling_time_s'])} / {p['iae']:.3g}"

    out = ["### Welding family (step 0 -> 50 K/s, 15 s; converged = settled in ±2 %)", "",
           "| plant | " + " | ".join(f"{c} converged / settling s / IAE" for c in ALL) + " |",
           "|---" * (len(ALL) + 1) + "|"]
    return "\n".join(out + _family_rows(welding_family_runs(ALL), cell))


RAMPS = ("welding-ramp-up", "welding-ramp-down")
#: SPEC §5: a ramp is tracked when its final |e| is within this % of its span
RAMP_TRACK_PCT = 1.0


def ramp_of(base: str):
    """The moving phase of the ramp scenario ``base`` and its span (output units)."""
    ramp = next(ph for ph in scenarios.load(base).phases
                if ph.start is not None and ph.start != ph.end)
    return ramp, abs(ramp.end - ramp.start)


def ramp_pct(s: dict, ramp, span: float) -> tuple[float, float]:
    """The ramp phase's final |e| as % of its span, and its IAE."""
    p = next(q for q in s["phases"] if q["name"] == ramp.name)
    return 100.0 * p["final_abs_error"] / span, p["iae"]


def family_failures(law: str, sets: list[str] | None = None,
                    bases=("welding-step",) + RAMPS) -> list[tuple[str, str]]:
    """The cells of the welding family on ``bases`` that ``law`` fails: not converged, or (a
    ramp) not tracked within :data:`RAMP_TRACK_PCT` of its span; as (plant, scenario)."""
    fails = []
    for base in bases:
        ramp = ramp_of(base) if base in RAMPS else None
        for tag, runs in welding_family_runs([law], sets, base):
            s = runs[law]
            if isinstance(s, str) or not s["converged"] or (
                    ramp and ramp_pct(s, *ramp)[0] > RAMP_TRACK_PCT):
                fails.append((tag, base))
    return fails


def failed_plants(fails: list[tuple[str, str]]) -> list[str]:
    """The plants of ``family_failures``' cells (one scenario's: each once)."""
    return [tag for tag, _ in fails]


def ramp_family() -> str:
    """The welding family on the two ramp scenarios: SPEC §5's tracking criterion per plant."""
    out = []
    for base in RAMPS:
        ramp, span = ramp_of(base)

        def cell(s: dict, ramp=ramp, span=span) -> str:
            pct, iae = ramp_pct(s, ramp, span)
            mark = "**" if pct > RAMP_TRACK_PCT else ""
            return f"{_converged(s)} / {mark}{pct:.2g}{mark} / {iae:.3g}"

        out += [f"### Welding family on {base} (ramp {ramp.start:g} -> {ramp.end:g} K/s in "
                f"{ramp.duration_s:g} s, then hold; final |e| of the ramp as % of its span)", "",
                "| plant | " + " | ".join(f"{c} converged / ramp final \\|e\\| % / ramp IAE"
                                        for c in ALL) + " |",
                "|---" * (len(ALL) + 1) + "|"]
        out += _family_rows(welding_family_runs(ALL, base=base), cell) + [""]
    return "\n".join(out).rstrip()


#: the fixed-PI grid (``fixed-pi``): this many log-spaced kp and ki over tune_pi's ranges
FIXED_PI_POINTS = 41
#: the two cells that bound a fixed PI's integral gain from both sides: (plant, scenario)
LOW_GAIN_RAMP, HIGH_GAIN_STEP = ("gain ×0.1", "welding-ramp-up"), ("gain ×30", "welding-step")


def fixed_pi(points: int = FIXED_PI_POINTS) -> str:
    """The best fixed PI for the family, not for the nominal plant: over a ``points`` x
    ``points`` log grid of (kp, ki) (kd = 0), the gains that fail the fewest of the welding
    family's 12 step cells, and of all 36 cells, and among those the least welding-step IAE;
    and the integral gains that pass the low-gain ramp and the high-gain step."""
    kps = np.logspace(*np.log10(tune_pi.KP_RANGE), points)
    kis = np.logspace(*np.log10(tune_pi.KI_RANGE), points)
    grid = [(float(kp), float(ki), {(_plant(tag), base) for tag, base in
                                    family_failures("pid", tune_pi.pi_sets(kp, ki))})
            for kp in kps for ki in kis]

    def fewest(count):
        n = min(count(f) for _, _, f in grid)
        return min(((kp, ki) for kp, ki, f in grid if count(f) == n),
                   key=lambda g: tune_pi.iae(*g))

    nominal = laws.params_of(scenarios.load("welding-step"), "pid")
    least = tune_pi.iae(nominal["kp"], nominal["ki"])
    out = ["### The best fixed PI for the whole welding family", "",
           f"{points} × {points} log-spaced (kp, ki), kp {tune_pi.KP_RANGE[0]:g}–"
           f"{tune_pi.KP_RANGE[1]:g}, ki {tune_pi.KI_RANGE[0]:g}–{tune_pi.KI_RANGE[1]:g}, kd = 0; "
           "a cell fails when the run does not converge or (a ramp) ends more than "
           f"{RAMP_TRACK_PCT:g} % of its span behind.", "",
           "| the PI is tuned for | kp | ki | welding-step IAE | ×least-IAE PI | "
           "settling s | control TV | cells of the 36 it fails |", "|---" * 8 + "|"]

    def row(label: str, law: str, sets: list[str], gains=("-", "-")) -> str:
        p = run_summary("welding-step", sets, law)["phases"][0]
        return (f"| {label} | {gains[0]} | {gains[1]} | {p['iae']:.3g} | "
                f"{p['iae'] / least:.2f} | {fmt(p['settling_time_s'])} | "
                f"{p['control_tv']:.3g} | {_grouped(family_failures(law, sets))} |")

    for label, (kp, ki) in (
            ("the nominal plant (least IAE: the shipped baseline)", (nominal["kp"], nominal["ki"])),
            ("the fewest failed step cells",
             fewest(lambda f: sum(base == "welding-step" for _, base in f))),
            ("the fewest failed cells of all 36", fewest(len))):
        out.append(row(label, "pid", tune_pi.pi_sets(kp, ki), (f"{kp:.3g}", f"{ki:.3g}")))
    out.append(row("RC-SMFLC, its defaults (no tuning)", "rcsmflc", []))
    low = [ki for _, ki, f in grid if LOW_GAIN_RAMP not in f]
    high = [ki for _, ki, f in grid if HIGH_GAIN_STEP not in f]
    both = sum(LOW_GAIN_RAMP not in f and HIGH_GAIN_STEP not in f for _, _, f in grid)
    out += ["", f"Of the {len(grid)} PIs, {len(low)} pass {_label(LOW_GAIN_RAMP)} (all with "
            f"ki ≥ {fmt(min(low, default=None))}), {len(high)} pass {_label(HIGH_GAIN_STEP)} "
            f"(all with ki ≤ {fmt(max(high, default=None))}), {both} pass both."]
    return "\n".join(out)


def _plant(tag: str) -> str:
    """A family plant's label without its widened torch ("gain ×0.1 (u_max ...)")."""
    return tag.split(" (")[0]


def _label(cell: tuple[str, str]) -> str:
    return f"{cell[0]} / {cell[1].removeprefix('welding-')}"


def _grouped(fails: list[tuple[str, str]]) -> str:
    """``family_failures``' cells as "N: scenario: plant, plant; scenario: ..."."""
    by: dict[str, list[str]] = {}
    for tag, base in fails:
        by.setdefault(base.removeprefix("welding-"), []).append(_plant(tag))
    return f"{len(fails)}" + "".join(f"{'; ' if i else ': '}{b}: {', '.join(ps)}"
                                     for i, (b, ps) in enumerate(by.items()))


def rover_family() -> str:
    robots = ("models/rover.xml", "models/rover.urdf", "models/diffbot.urdf")
    out = ["### Rover family (flat 30 m, then the grade for 60 m, then flat 40 m; ±0.05 m/s band)",
           "", "| robot | payload | grade | " + " | ".join(
               f"{c} converged / worst settling s / IAE" for c in ALL) + " |",
           "|---" * (len(ALL) + 3) + "|"]
    for robot in robots:
        probe = run_summary("rover-uphill", [f"rover.robot={robot}",
                                             "terrain.segments.1.length_m=10",
                                             "terrain.segments.2.length_m=10"], "none")
        if isinstance(probe, str):
            raise SystemExit(f"{robot}: {probe}")
        m = probe["mass_kg"]
        for frac in (0.0, 0.5, 1.0):
            for grade in (0.15, -0.15):
                sets = [f"rover.robot={robot}", f"rover.payload_kg={frac * m:.3f}",
                        "terrain.segments.1.length_m=60", f"terrain.segments.1.grade={grade}",
                        "terrain.segments.2.length_m=40", "terrain.segments.2.grade=0"]
                row = [robot.split("/")[-1], f"{frac:.0%}", f"{grade:+.0%}"]
                for law in ALL:
                    s = run_summary("rover-uphill", sets, law)
                    if isinstance(s, str):
                        row.append(f"failed: {s[:60]}")
                        continue
                    graded = s["phases"][1:]
                    st = [p["settling_time_s"] for p in graded]
                    worst = None if any(x is None for x in st) else max(st)
                    iae = sum(p["iae"] for p in graded)
                    row.append(f"{'yes' if s['converged'] else '**no**'} / {fmt(worst)} / {iae:.3g}")
                out.append("| " + " | ".join(row) + " |")
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--part", default="all",
                    choices=("gap", "welding-family", "ramp-family", "fixed-pi", "rover-family",
                             "all"))
    ap.add_argument("--seeds", type=int, default=10)
    a = ap.parse_args(argv)
    parts = {"gap": lambda: gap(a.seeds), "welding-family": welding_family,
             "ramp-family": ramp_family, "fixed-pi": fixed_pi, "rover-family": rover_family}
    for name, fn in parts.items():
        if a.part in (name, "all"):
            print(fn(), end="\n\n", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
