"""Command line: ``rcsmflc list`` and ``rcsmflc run SCENARIO [...]``.

Exit status: 0 when the run completed (converged or not), 2 for bad input (one line on
stderr naming the field), 1 when the run itself failed (a plant fault, a numerical error).
"""

from __future__ import annotations

import argparse
import json
import sys

from . import scenario as scenarios
from .config import ConfigError
from .plant import PlantFault


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit 2, like every other bad input
        self.exit(2, f"rcsmflc: error: {message}\n")


def _parser() -> argparse.ArgumentParser:
    ap = _Parser(prog="rcsmflc", description="RC-SMFLC (Tzafestas & Rigatos 1999) scenarios.")
    sub = ap.add_subparsers(dest="command", required=True, parser_class=_Parser)
    sub.add_parser("list", help="built-in scenarios, one line each")
    run = sub.add_parser("run", help="run a scenario headless")
    run.add_argument("scenario", help="built-in name or path to a .toml file")
    run.add_argument("--controller", help="controller name (overrides controller.name)")
    run.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                     help="override a scenario field by its dotted key (repeatable)")
    run.add_argument("--seed", type=int, help="random seed (noise, rolling terrain)")
    run.add_argument("--json", action="store_true", help="print exactly one JSON object")
    return ap


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.command == "list":
            return _list()
        return _run(args)
    except ConfigError as exc:
        print(f"rcsmflc: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("rcsmflc: interrupted", file=sys.stderr)
        return 130


def _list() -> int:
    for name, path in scenarios.builtin().items():
        try:
            desc = scenarios.load_raw(str(path))[0].get("description", "")
        except ConfigError:
            desc = "(unreadable)"
        print(f"{name:20s} {desc.splitlines()[0] if desc else ''}")
    return 0


def _run(args) -> int:
    from .runner import run

    scn = scenarios.load(args.scenario, args.overrides, args.controller, args.seed)
    try:
        result = run(scn)
    except (PlantFault, FloatingPointError) as exc:
        print(f"rcsmflc: run failed: {exc}", file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps(result.summary))
    else:
        print(format_table(result.summary))
    return 0


def format_table(summary: dict) -> str:
    """A readable per-phase table of a run summary."""
    head = (f"{summary['scenario']} | plant {summary['plant']} | controller "
            f"{summary['controller']} | seed {summary['seed']} | {summary['steps']} steps, "
            f"{summary['sim_time_s']:.1f} s simulated in {summary['wall_time_s']:.2f} s | "
            f"converged: {'yes' if summary['converged'] else 'no'}")
    cols = ("phase", "start_s", "settle_s", "final|e|", "max|e|", "IAE", "overshoot", "TV", "events",
            "cross")
    rows = [cols]
    for p in summary["phases"]:
        st = p["settling_time_s"]
        rows.append((p["name"], f"{p['start_s']:.2f}", "-" if st is None else f"{st:.2f}",
                     f"{p['final_abs_error']:.4g}", f"{p['max_abs_error']:.4g}", f"{p['iae']:.4g}",
                     f"{p['overshoot']:.4g}", f"{p['control_tv']:.4g}", str(p["events"]),
                     str(p["crossings"])))
    widths = [max(len(r[i]) for r in rows) for i in range(len(cols))]
    lines = [head] + ["  ".join(c.rjust(w) if i else c.ljust(w) for i, (c, w) in
                                enumerate(zip(r, widths))) for r in rows]
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())
