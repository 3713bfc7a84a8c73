"""Regenerate ``docs/figures/``: the paper's result figures (Figs. 19-21, 23-26) from our runs.

    python tools/figures.py [--out docs/figures] [--only fig25 ...]

Each figure is a full run of a shipped scenario (default seed, no overrides), drawn by
:func:`rcsmflc.views.plot.run_figure` with the RC-SMFLC (robust, the default) against the tuned PI
and, where it shows how the paper's law fails, the faithful law.  Needs the ``[plots]``
extra (matplotlib).  The files are PNG, 1200 px wide; each is written to a temporary file
and renamed.  ``sweep-plant-robustness.png`` is ``rcsmflc plot --sweep`` of the shipped
``scenarios/sweeps/plant-robustness.toml`` (210 short welding-model runs, swept first).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

from rcsmflc.runs import scenario as scenarios  # noqa: E402
from rcsmflc.runs.runner import run  # noqa: E402
from rcsmflc.views import plot  # noqa: E402

BOTH = ("rcsmflc", "pid")
ALL3 = ("rcsmflc", "pid", "rcsmflc-faithful")
#: file stem -> (scenario, controllers, rover panels or None, time range or None, title)
FIGURES = {
    "fig19-welding-step": (
        "welding-step", ALL3, None, (0.0, 5.0),
        "Fig. 19: welding cooling rate, set-point step 0 → 50 K/s (first 5 s of 15)"),
    "fig20-welding-ramp-up": (
        "welding-ramp-up", BOTH, None, None,
        "Fig. 20: welding, ramp set-point with positive slope"),
    "fig21-welding-ramp-down": (
        "welding-ramp-down", BOTH, None, None,
        "Fig. 21: welding, ramp set-point with negative slope"),
    "fig23-rover-uphill-speed": (
        "rover-uphill", ALL3, ("speed", "grade"), None,
        "Fig. 23: rover speed, uphill +5 % then +10 % at 4.2 m/s"),
    "fig24-rover-uphill-control": (
        "rover-uphill", ALL3, ("force", "universe"), None,
        "Fig. 24: rover uphill, the control: F_RC against m g sin θ, the RC-SMFLC's universe"),
    "fig25-rover-downhill-speed": (
        "rover-downhill", ALL3, ("speed", "grade"), None,
        "Fig. 25: rover speed, downhill −10 % then −5 % at 4.2 m/s"),
    "fig26-rover-downhill-control": (
        "rover-downhill", ALL3, ("force", "universe"), None,
        "Fig. 26: rover downhill, the control: F_RC (a brake) against m g sin θ, the universe"),
}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(REPO / "docs" / "figures"), help="folder")
    ap.add_argument("--only", nargs="*", help="file stems (default: all)")
    args = ap.parse_args(argv)
    plt = plot._matplotlib()
    out = Path(args.out)
    cache: dict = {}
    for stem, (scn_name, names, panels, xlim, title) in FIGURES.items():
        if args.only and stem not in args.only:
            continue
        t0 = time.perf_counter()
        results = []
        for n in names:
            if (scn_name, n) not in cache:
                cache[scn_name, n] = run(scenarios.load(scn_name, [], n))
            results.append(cache[scn_name, n])
        s = results[0].summary
        where = (f"robot {Path(s['robot']).name}" if s.get("robot") else "plant welding")
        fig = plot.run_figure(plt, results, list(names), panels=panels, xlim=xlim,
                              title=f"{title}\n{scn_name} · {where} · seed {s['seed']} · "
                                    f"{' vs '.join(names)}",
                              figsize=(12.0, 6.5) if panels else plot.FIGSIZE_IN)
        path = out / f"{stem}.png"
        plot.save(fig, path)
        plt.close(fig)
        print(f"{path}  ({time.perf_counter() - t0:.1f} s)")
    stem = "sweep-plant-robustness"
    if not args.only or stem in args.only:
        import tempfile

        from rcsmflc import cli

        t0 = time.perf_counter()
        with tempfile.TemporaryDirectory() as td:
            lines = Path(td) / "plant-robustness.jsonl"
            spec = REPO / "scenarios" / "sweeps" / "plant-robustness.toml"
            if cli.main(["sweep", str(spec), "--out", str(lines), "--quiet"]) != 0:
                return 1
            path = out / f"{stem}.png"
            if cli.main(["plot", "--sweep", str(lines), "--out", str(path)]) != 0:
                return 1
        print(f"{path}  ({time.perf_counter() - t0:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
