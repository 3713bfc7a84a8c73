"""The extracted rule bases against the law they came from (issue 16): a Markdown section.

    python tools/rulebase_results.py [--fits reached,all] [--seed N] [--prose]

For each source scenario the RC-SMFLC runs it, ``rcsmflc extract`` forms the 7 x 7 rule base
from the run (once per ``--fit``), and the rule base then drives the source scenario and the
others listed for it (``--controller rulebase``); the law runs each of them too.  One row per
phase: settling time (s, "-" = outside the band at the phase's end), final |e|, IAE and
control TV of the law and of the rule base.  Nothing is tuned per row; the figures are those
of ``rcsmflc run SCENARIO --json`` with each controller.  The section printed is the one in
docs/results.md ("Rule bases extracted from runs").
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import textwrap
from pathlib import Path

from rcsmflc.control import rulebase
from rcsmflc.runs import scenario as scenarios
from rcsmflc.runs.runner import run

#: one grade where rover-uphill has two: one operating point of F_RC after the flat
ONE_GRADE = ("terrain.segments.1.grade=0.1",)
#: where each rule base is learnt (scenario, overrides) and where it is driven, the first of
#: them where it was learnt
CASES = [
    (("welding-step", ()), (("welding-step", ()), ("welding-ramp-up", ()),
                            ("welding-ramp-down", ()))),
    (("rover-uphill", ()), (("rover-uphill", ()), ("rover-downhill", ()))),
    (("rover-downhill", ()), (("rover-downhill", ()), ("rover-uphill", ()))),
    (("rover-uphill", ONE_GRADE), (("rover-uphill", ONE_GRADE),)),
]
LAW = "rcsmflc"


def _fmt(x, digits=3) -> str:
    return "-" if x is None else f"{x:.{digits}g}"


def _label(name: str, sets) -> str:
    return name + "".join(f" `{s}`" for s in sets)


def measure(fits: list[str], seed: int | None) -> list[dict]:
    """One record per (case, fit, driven-on scenario, phase): the law's and the base's phase
    metrics, with the base's own output at e = edot = 0 and the law's mean u (F_RC on the
    rover) over the phase's last second."""
    records = []
    with tempfile.TemporaryDirectory() as tmp:
        for k, (learn, targets) in enumerate(CASES):
            learnt = run(scenarios.load(learn[0], learn[1], controller=LAW, seed=seed))
            for fit in fits:
                rb = rulebase.extract(learnt, fit_from=fit, overrides=learn[1])
                path = rulebase.write(rb, Path(tmp) / f"{k}-{fit}.toml")
                for name, sets in targets:
                    law = learnt if (name, sets) == learn else run(
                        scenarios.load(name, sets, controller=LAW, seed=seed))
                    base = run(scenarios.load(name, [*sets, f"controller.rulebase.file={path}"],
                                              controller="rulebase", seed=seed))
                    t, u = law.trace.t_s, law.trace.u
                    for pl, pb in zip(law.summary["phases"], base.summary["phases"]):
                        last = (t >= pl["end_s"] - 1.0) & (t < pl["end_s"])
                        records.append(dict(
                            source=_label(*learn), learn=learn, fit=fit, rb=rb,
                            target=_label(name, sets), driven=(name, sets), law=pl, base=pb,
                            converged=base.summary["converged"],
                            law_u_last_s=float(u[last].mean())))
    return records


def section(records: list[dict]) -> str:
    """The Markdown table (and which bases converged) of :func:`measure`'s records."""
    head = ("| base learnt on | fit | filled | driven on | phase | law settle s | base settle s "
            "| law final \\|e\\| | base final \\|e\\| | law IAE | base IAE | law TV | base TV |")
    lines = [head, "|" + "---|" * 13]
    converged = {}
    for r in records:
        pl, pb = r["law"], r["base"]
        converged[f"{r['source']} ({r['fit']}) on {r['target']}"] = r["converged"]
        lines.append(
            f"| {r['source']} | {r['fit']} | {r['rb'].filled_count}/49 | {r['target']} | "
            f"{pl['name']} | {_fmt(pl['settling_time_s'])} | {_fmt(pb['settling_time_s'])} | "
            f"{_fmt(pl['final_abs_error'])} | {_fmt(pb['final_abs_error'])} | "
            f"{_fmt(pl['iae'])} | {_fmt(pb['iae'])} | {_fmt(pl['control_tv'])} | "
            f"{_fmt(pb['control_tv'])} |")
    return "\n".join(lines) + "\n\nRule base converged (every phase settled): " + \
        "; ".join(f"{k}: {'yes' if v else 'no'}" for k, v in converged.items()) + ".\n"


def prose(records: list[dict]) -> str:
    """docs/rulebases.md's "What it does", its figures from :func:`measure`'s records (the
    default fit, ``reached``)."""
    ours = [r for r in records if r["fit"] == "reached"]
    weld = [r for r in ours if r["learn"] == ("welding-step", ())]
    home = next(r for r in weld if r["driven"] == r["learn"])
    hold = next(r for r in weld if r["driven"][0] == "welding-ramp-up" and r["law"]["name"] == "hold")
    grades = [r for r in ours if r["learn"] == r["driven"] == ("rover-uphill", ())]
    away = [r["base"]["final_abs_error"] for r in ours if r["learn"][0].startswith("rover")
            and r["driven"] != r["learn"] and r["base"]["settling_time_s"] is None]
    f_rc = ", ".join(f"{r['law_u_last_s']:.3g}" for r in grades[:-1]) + \
        f" and {grades[-1]['law_u_last_s']:.3g} N"
    text = (
        "**What it does** ([results.md](results.md#rule-bases-extracted-from-runs-issue-16)): "
        "the welding-step base drives welding-step to convergence (settled in "
        f"{_fmt(home['base']['settling_time_s'])} s, final |e| "
        f"{_fmt(home['base']['final_abs_error'], 2)} K/s); it has no integrator, so elsewhere it "
        f"leaves the steady error its fixed u ≈ {_fmt(home['rb'].output(0.0, 0.0))} kW at "
        f"e = ė = 0 gives ({_fmt(hold['base']['final_abs_error'])} K/s at the ramps' 80 K/s "
        "hold).  On the rover the law holds e near 0 on every grade, so its F_RC at e ≈ 0 (the "
        f"mean over each phase's last second of rover-uphill) is {f_rc}: rolling resistance on "
        "the flat, and the grade's share on top of it.  One memoryless map cannot hold all "
        f"three, and the bases leave {min(away):.2g}–{max(away):.2g} m/s on the grades they do "
        "not match.")
    return textwrap.fill(text, width=95, initial_indent="* ", subsequent_indent="  ",
                         break_on_hyphens=False) + "\n"


def _fits(text: str) -> list[str]:
    fits = text.split(",")
    bad = [f for f in fits if f not in rulebase.FITS]
    if bad:
        raise argparse.ArgumentTypeError(f"{bad[0]!r} is not allowed (allowed: "
                                         f"{', '.join(rulebase.FITS)})")
    return fits


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fits", type=_fits, default=list(rulebase.FITS),
                    help="which samples to fit, comma-separated (default: reached,all)")
    ap.add_argument("--seed", type=int, default=None,
                    help="seed of every run (default: the scenarios' own)")
    ap.add_argument("--prose", action="store_true",
                    help="docs/rulebases.md's paragraph (its figures measured) instead of the table")
    args = ap.parse_args(argv)  # bad input: argparse's one line, exit 2
    records = measure(args.fits if not args.prose else ["reached"], args.seed)
    print(prose(records) if args.prose else section(records), end="" if args.prose else "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
