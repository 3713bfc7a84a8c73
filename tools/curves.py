"""The robust law against the tuned PI on welding set-points that move: the shipped ramps and
the curves of issue 29 (2), per phase.

    python tools/curves.py [--set KEY=VALUE ...]

Prints the Markdown table of ``docs/results.md`` ("Set-points that curve"): per phase of
welding-ramp-up, welding-ramp-down, welding-parabola and welding-sine, the IAE and the final
|e| (also as % of the set-point's range) of ``rcsmflc`` with its defaults and of the PI with
the scenario's least-IAE gains (``tools/tune_pi.py``), and whether each hold settled (2 %
band).  ``--set`` applies to both laws' runs (e.g. ``controller.ramp_gain=false``).  Nothing
is tuned per row.
"""

from __future__ import annotations

import argparse
import sys

from rcsmflc.runs import scenario as scenarios
from rcsmflc.runs.runner import run

#: the scenarios and the set-point's range each is judged against (K/s)
CURVES = (("welding-ramp-up", 80.0), ("welding-ramp-down", 60.0),
          ("welding-parabola", 80.0), ("welding-sine", 60.0))
LAWS = ("rcsmflc", "pid")


def _phases(name: str, law: str, sets: list[str]) -> list[dict]:
    return run(scenarios.load(name, sets, law)).summary["phases"]


def _settled(p: dict) -> str:
    return "" if p["name"] != "hold" else (" (settled)" if p["settling_time_s"] is not None
                                           else " (**not settled**)")


def table(sets: list[str]) -> str:
    """The table's rows: scenario, phase, then per law IAE and final |e| (% of the range)."""
    out = ["| scenario (range) | phase | rcsmflc IAE | rcsmflc final \\|e\\| (% of range) | "
           "PI IAE | PI final \\|e\\| (% of range) |", "|---|---|---|---|---|---|"]
    for name, span in CURVES:
        runs = {law: _phases(name, law, sets) for law in LAWS}
        for rc, pi in zip(runs["rcsmflc"], runs["pid"]):
            cells = []
            for p in (rc, pi):
                fe = p["final_abs_error"]
                pct = 100.0 * fe / span
                mark = "**" if pct > 1.0 else ""
                cells += [f"{p['iae']:.3g}", f"{fe:.2g} ({mark}{pct:.2g} %{mark}){_settled(p)}"]
            out.append(f"| {name} ({span:g} K/s) | {rc['name']} | " + " | ".join(cells) + " |")
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE")
    a = ap.parse_args(argv)
    print(table(a.sets))
    return 0


if __name__ == "__main__":
    sys.exit(main())
