"""The phase definitions of :mod:`rcsmflc.runs.metrics` on real runs (SPEC §3)."""

from __future__ import annotations

import numpy as np
import pytest

from rcsmflc.plants.welding import DEN, NUM
from rcsmflc.runs import scenario as scenarios
from rcsmflc.runs.metrics import terrain_phase_starts
from rcsmflc.runs.rover_run import build_profile
from rcsmflc.runs.runner import run

SHORT = ["terrain.segments.0.length_m=12", "terrain.segments.1.length_m=12",
         "terrain.segments.2.length_m=12"]


@pytest.mark.parametrize("name", ["rover-uphill", "rover-downhill"])
def test_a_terrain_phase_starts_where_its_grade_starts_to_change(name):
    """Under the robot's foremost wheel, the grade at the sample before a phase's first is
    still the previous segment's, and at the first it has moved toward the new grade by less
    than 1 % of the step (one 2 ms step is 8 mm of a 2 m blend); at the nominal boundary it
    is already half-way."""
    scn = scenarios.load(name, SHORT, controller="none")
    res = run(scn)
    profile = build_profile(scn)
    assert res.summary["front_contact_m"] == pytest.approx(0.35)  # the rover's front axle
    grade = profile.grade_at(res.trace.extra["x_m"] + res.summary["front_contact_m"])
    grades = profile.grades
    phases = res.summary["phases"]
    assert len(phases) == len(grades)
    for i in range(1, len(grades)):
        a = int(round(phases[i]["start_s"] / scn.rover.timestep_s))
        step = grades[i] - grades[i - 1]
        assert grade[a - 1] == grades[i - 1], (i, grade[a - 1])
        moved = (grade[a] - grades[i - 1]) / step
        assert 0.0 < moved < 0.01, (i, moved)


def test_terrain_phase_starts_are_the_first_samples_at_or_past_each_blend():
    """Given the run's positions, each phase starts at the first sample at or past its blend
    start (the first phase at sample 0), and a segment never reached starts at the end."""
    x = np.array([0.5, 1.0, 1.5, 2.0, 2.5])
    assert terrain_phase_starts(x, [0.0, 1.2, 2.0, 9.0]) == [0, 2, 3, 5]


#: the welding model with 30x its gain under a PI (kp 0.0426, ki 0.273) that settles the step
#: on every other plant of the welding family: the torch bottoms out at 0 kW and the loop
#: cycles above the set-point, e between 0.63 and 3.98 K/s (band 1 K/s), period about 0.7 s
CYCLING_PI = f"""plant = "lti"
phases = [{{ name = "step", duration_s = 15.0, start = 50.0, end = 50.0 }}]
[lti]
sample_period_s = 0.01
u_min = 0.0
u_max = 10.0
num = {[30.0 * c for c in NUM]!r}
den = {list(DEN)!r}
[controller]
name = "pid"
[controller.pid]
tuning = "manual"
kp = 0.0426
ki = 0.273
[metrics]
band_rel = 0.02
"""


def test_a_loop_that_cycles_through_the_band_has_not_settled_when_it_ends_inside(tmp_path):
    """A limit cycle whose last sample happens to fall inside the band is not settled: the
    phase is settled only if |e| stays in the band over the whole final window (its last
    10 %, where final |e| is 2.26 K/s against a 1 K/s band); judged by the last sample alone,
    this run read "settled at 14.98 s" and converged."""
    path = tmp_path / "cycling.toml"
    path.write_text(CYCLING_PI, encoding="utf-8")
    r = run(scenarios.load(str(path)))
    phase = r.summary["phases"][0]
    e = np.abs(r.trace.y - r.trace.y_d)
    assert e[-1] <= 1.0 < e[-150:].max()  # ends inside the band, cycles out of it
    assert phase["final_abs_error"] > 2.0
    assert phase["settling_time_s"] is None
    assert not r.summary["converged"]
