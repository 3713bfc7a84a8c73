"""The heading loop on the side slope: docs/scenarios.md's table and the text beside it.

    python tools/heading_table.py

rover-sideslope with the speed loop ``rcsmflc`` in every row and each heading-loop controller
(``rcsmflc``, ``pid`` critically damped, ``none``): lateral drift (m) and the largest |heading
error| (rad) over the run, the speed phases settled to ±0.05 m/s, each phase's settling time
(s) and IAE (m); then the speed loop's control TV against the tuned speed PI's on the graded
phases, and the diffbot with and without the loop.  The figures are those of ``rcsmflc run
rover-sideslope --set heading.controller=NAME --json``; nothing is tuned per row.
"""

from __future__ import annotations

import sys

from rcsmflc.runs import scenario as scenarios
from rcsmflc.runs.runner import run

SCENARIO = "rover-sideslope"
HEADING = ("rcsmflc", "pid", "none")


def _run(speed: str, heading: str, *sets: str):
    return run(scenarios.load(SCENARIO, [f"heading.controller={heading}", *sets], speed),
               partial=True)


def _g(x, digits=2) -> str:
    return "-" if x is None else f"{x:.{digits}g}"


def main() -> int:
    rows = {h: _run("rcsmflc", h).summary for h in HEADING}
    print("| heading loop | lateral drift | max \\|heading\\| | speed phases settled (±0.05 m/s) "
          "| settling s flat / +10 % / −5 % | IAE flat / +10 % / −5 % |")
    print("|---|---|---|---|---|---|")
    for h, s in rows.items():
        ph = s["phases"]
        settled = sum(p["settling_time_s"] is not None for p in ph)
        label = f"`{h}`" + (" (critically damped)" if h == "pid" else "")
        print(f"| {label} | {s['lateral_drift_m']:.3g} m | {s['max_abs_heading_error_rad']:.3g} rad "
              f"| {settled} / {len(ph)} | {' / '.join(_g(p['settling_time_s'], 3) for p in ph)} "
              f"| {' / '.join(_g(p['iae']) for p in ph)} |")
    pid = _run("pid", "rcsmflc").summary
    graded = [i for i, p in enumerate(pid["phases"]) if p.get("grade")]
    ratios = [rows["rcsmflc"]["phases"][i]["control_tv"] / pid["phases"][i]["control_tv"]
              for i in graded]
    print()
    pid_tv = " and ".join(f"{pid['phases'][i]['control_tv']:.3g}" for i in graded)
    print(f"The speed loop's control TV with the `rcsmflc` heading loop is {min(ratios):.2f}–"
          f"{max(ratios):.2f}× that of the tuned speed PI on the graded phases (`--controller "
          f"pid`: {pid_tv} N).")
    diff = {h: _run("rcsmflc", h, "rover.robot=diffbot") for h in HEADING}
    held = {h: r.summary for h, r in diff.items() if r.error is None}
    fell = {h: r for h, r in diff.items() if r.error is not None}
    print("On the diffbot: " + "; ".join(
        f"`{h}` drift {s['lateral_drift_m']:.2g} m, |heading| ≤ {s['max_abs_heading_error_rad']:.2g} rad"
        for h, s in held.items()) + "; " + "; ".join(
        f"`{h}` stops {r.trace.t_s[-1]:.2g} s in ({r.error.split(': ', 2)[-1]})"
        for h, r in fell.items()) + ".")
    return 0


if __name__ == "__main__":
    sys.exit(main())
