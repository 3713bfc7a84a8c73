"""The extracted rule bases against the law they came from (issue 16): a Markdown section.

    python tools/rulebase_results.py [--fits reached,all] [--seed N]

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


def section(fits: list[str], seed: int | None) -> str:
    """The Markdown table (and the filled counts) for every case and fit."""
    head = ("| base learnt on | fit | filled | driven on | phase | law settle s | base settle s "
            "| law final \\|e\\| | base final \\|e\\| | law IAE | base IAE | law TV | base TV |")
    lines = [head, "|" + "---|" * 13]
    converged = []
    with tempfile.TemporaryDirectory() as tmp:
        for k, (learn, targets) in enumerate(CASES):
            source = _label(*learn)
            learnt = run(scenarios.load(learn[0], learn[1], controller=LAW, seed=seed))
            for fit in fits:
                rb = rulebase.extract(learnt, fit_from=fit, overrides=learn[1])
                path = rulebase.write(rb, Path(tmp) / f"{k}-{fit}.toml")
                for name, sets in targets:
                    target = _label(name, sets)
                    law = learnt if (name, sets) == learn else run(
                        scenarios.load(name, sets, controller=LAW, seed=seed))
                    base = run(scenarios.load(name, [*sets, f"controller.rulebase.file={path}"],
                                              controller="rulebase", seed=seed))
                    converged.append(f"{source} ({fit}) on {target}: "
                                     f"{'yes' if base.summary['converged'] else 'no'}")
                    for pl, pb in zip(law.summary["phases"], base.summary["phases"]):
                        lines.append(
                            f"| {source} | {fit} | {rb.filled_count}/49 | {target} | {pl['name']} | "
                            f"{_fmt(pl['settling_time_s'])} | {_fmt(pb['settling_time_s'])} | "
                            f"{_fmt(pl['final_abs_error'])} | {_fmt(pb['final_abs_error'])} | "
                            f"{_fmt(pl['iae'])} | {_fmt(pb['iae'])} | {_fmt(pl['control_tv'])} | "
                            f"{_fmt(pb['control_tv'])} |")
    return "\n".join(lines) + "\n\nRule base converged (every phase settled): " + \
        "; ".join(converged) + ".\n"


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
    args = ap.parse_args(argv)  # bad input: argparse's one line, exit 2
    print(section(args.fits, args.seed))
    return 0


if __name__ == "__main__":
    sys.exit(main())
