"""The rover plot's "what the grade needs" line (issue 31, point 8): the grade and the
rolling resistance, from the robot model's own parameters, on a real run."""

from __future__ import annotations

import numpy as np
import pytest

from rcsmflc.runs import laws
from rcsmflc.runs.rover_run import build_plant
from rcsmflc.runs.runner import run

plot = pytest.importorskip("rcsmflc.views.plot")
SHORT = ["terrain.segments.1.length_m=30", "terrain.segments.2.length_m=30"]


def test_the_need_line_meets_the_adaptive_term_on_the_flat_and_the_grades():
    """Where the speed has settled (the last second of each phase), F_RC of the robust law
    is within 1 N of the drawn need m g sin(theta) + b v_d / r^2: 7.47 N on the flat (the
    rover's wheel damping 0.04 N m s at 4.2 m/s, r = 0.15 m), where m g sin(theta) alone
    is 0 and would leave the 7.5 N gap of the issue."""
    scn = laws.load("rover-uphill", SHORT, "rcsmflc")
    res = run(scn)
    assert plot.wheel_damping_nms(res.model) == pytest.approx(build_plant(scn).wheel_damping_nms,
                                                              rel=1e-12)
    plt = plot.matplotlib_pyplot()
    fig = plot.run_figure(plt, [res], ["rcsmflc"], panels=("force",))
    (line,) = [ln for ln in fig.axes[0].get_lines()
               if ln.get_label().startswith("m g sin θ + b v_d / r²")]
    assert "rolling resistance" in line.get_label()
    need = np.asarray(line.get_ydata())
    f_rc = np.asarray(res.trace.extra["f_rc_n"])
    t = res.trace.t_s
    for p in res.summary["phases"]:
        last = (t >= p["end_s"] - 1.0) & (t < p["end_s"])
        assert np.max(np.abs(f_rc[last] - need[last])) < 1.0, p["name"]
    flat = (t >= res.summary["phases"][0]["end_s"] - 1.0) & (t < res.summary["phases"][0]["end_s"])
    assert np.mean(need[flat]) == pytest.approx(0.04 * 4.2 / 0.15 ** 2, rel=1e-6)
    plt.close(fig)
