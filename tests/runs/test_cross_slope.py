"""Side slopes and the heading loop (issue 15), on real MuJoCo physics.

The terrain's cross grade tilts the ground across the path; the tyres' soft friction lets the
robot creep down it; the heading loop (rcsmflc.control.heading) holds the line through a torque
difference between the sides.  ``rover-sideslope`` runs 170 m in about half a second.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import required_params

from rcsmflc.control import base as controllers
from rcsmflc.plants.rover import RoverPlant, roll_pitch_from_quat
from rcsmflc.plants.terrain import GradeProfile, rolling_profile
from rcsmflc.runs import scenario as scenarios
from rcsmflc.runs.runner import run


def _parked_roll_pitch(profile: GradeProfile, kind: str) -> tuple[float, float]:
    plant = RoverPlant(profile, kind)
    for _ in range(500):  # 1 s with the motors off: the robot settles on its wheels
        plant.step(0.0)
    roll, pitch = roll_pitch_from_quat(np.array(plant.pose_view[3:]))
    return float(roll), float(pitch)


@pytest.mark.parametrize("kind", ["segments", "heightfield"])
@pytest.mark.parametrize("cross", [0.10, -0.20])
def test_a_parked_robot_rolls_by_the_cross_grade(kind, cross):
    """On a side slope of cross grade c (left side up for c > 0) the parked rover's chassis
    rolls by atan(c), to within 1e-3 rad, on both kinds of ground."""
    roll, pitch = _parked_roll_pitch(GradeProfile([(20.0, 0.0, cross)]), kind)
    assert roll == pytest.approx(math.atan(cross), abs=1e-3)
    assert abs(pitch) < 1e-3


def test_grade_and_cross_grade_together_tilt_the_robot_by_the_plane():
    """On the plane z = g x + c y the parked rover pitches by atan(g) and rolls by
    atan(c cos(atan g)), the roll of that plane about the chassis' own x axis."""
    g, c = 0.10, 0.15
    roll, pitch = _parked_roll_pitch(GradeProfile([(20.0, g, c)]), "segments")
    assert pitch == pytest.approx(math.atan(g), abs=1e-3)
    assert roll == pytest.approx(math.atan(c * math.cos(math.atan(g))), abs=1e-3)


def test_the_cross_grade_blends_as_the_grade_does():
    """cross_grade_at blends linearly over transition_m, centred on the boundary, as
    grade_at does, and the ground's height is h(x) + c(x) y."""
    p = GradeProfile([(10.0, 0.0, 0.0), (10.0, 0.1, -0.2)], transition_m=2.0)
    assert p.cross_grade_at(8.9) == 0.0
    assert p.cross_grade_at(10.0) == pytest.approx(-0.1)
    assert p.cross_grade_at(11.1) == pytest.approx(-0.2)
    xs = np.linspace(0, 20, 41)
    assert np.allclose(p.cross_grade_at(xs) / -0.2, p.grade_at(xs) / 0.1)
    assert p.surface_at(15.0, 2.0) == pytest.approx(p.height_at(15.0) - 0.4)


def test_a_rolling_profile_draws_cross_grades_within_its_bound_and_keeps_its_grades():
    """rolling_max_cross_grade draws each segment's cross grade within the bound, from its
    own random stream: the seed's grades are those drawn without it."""
    plain = rolling_profile(4, 300.0, 0.08)
    tilted = rolling_profile(4, 300.0, 0.08, max_cross_grade=0.1)
    assert np.array_equal(plain.grades, tilted.grades)
    c = tilted.cross_grades
    assert np.abs(c).max() <= 0.1 and np.abs(c).min() > 0.0 and len(set(c)) == len(c)


@pytest.fixture(scope="module")
def sideslope_runs():
    """rover-sideslope with each heading loop: name -> RunResult."""
    return {h: run(scenarios.load("rover-sideslope", [f"heading.controller={h}"]))
            for h in ("rcsmflc", "pid", "none")}


@pytest.fixture(scope="module")
def sideslope(sideslope_runs):
    """rover-sideslope with each heading loop: name -> summary."""
    return {h: r.summary for h, r in sideslope_runs.items()}


def test_without_a_heading_loop_the_side_slope_pushes_the_rover_off_its_line(sideslope_runs):
    """With heading.controller = none (equal torques on all wheels) the tyres' slip alone
    carries the rover more than 1 m down the 10 % side slope over the run (measured 2.9 m),
    downhill: toward +y, the lower side of cross_grade = -0.10."""
    r = sideslope_runs["none"]
    assert r.scenario.terrain.segments[0].cross_grade < 0
    assert r.summary["lateral_drift_m"] > 1.0
    assert r.trace.extra["pose"][-1, 1] > 1.0


@pytest.mark.parametrize("law", ["rcsmflc", "pid"])
def test_the_heading_loop_holds_the_line_and_the_speed_phases_still_settle(sideslope, law):
    """With the heading loop the lateral drift stays within 0.3 m (measured 0.04 m) and the
    heading within 0.035 rad (2 deg; measured 0.013), and every speed phase settles in the 2 %
    band with a final |e| under 0.005 m/s."""
    s = sideslope[law]
    assert s["converged"]
    assert s["lateral_drift_m"] <= 0.3
    assert s["max_abs_heading_error_rad"] <= 0.035
    for p in s["phases"]:
        assert p["settling_time_s"] is not None, p["name"]
        assert p["final_abs_error"] <= 0.005, p["name"]
        assert p["max_abs_heading_error_rad"] <= 0.035, p["name"]


def test_the_heading_loop_leaves_the_paper_cases_as_they_were():
    """On the paper's straight slopes (no cross grade) the heading loop has nothing to hold:
    each phase's IAE with it is within 2 % of the IAE without it."""
    on = run(scenarios.load("rover-uphill")).summary
    off = run(scenarios.load("rover-uphill", ["heading.controller=none"])).summary
    for a, b in zip(on["phases"], off["phases"]):
        assert a["iae"] == pytest.approx(b["iae"], rel=0.02), a["name"]


def test_the_pid_heading_loop_gets_critically_damped_gains_from_the_model(sideslope):
    """heading.pid with tuning = critical-damping gets ki = J Kp^2 / 4 with J the yaw inertia
    referred to one wheel (I_zz r / (N w), from the compiled model), as the speed PI does
    with m_eff."""
    h = sideslope["pid"]["heading"]
    assert h["pid"]["kp"] == 0.0 and h["pid"]["kd"] == 0.0
    assert h["pid"]["ki"] == pytest.approx(h["yaw_inertia_nm_s2"] * 40.0**2 / 4.0)


@pytest.mark.parametrize("argv, words", [
    (["--set", "terrain.segments.1.cross_grade=1.0"], ["terrain.segments[1].cross_grade",
                                                        "friction"]),
    (["--set", "terrain.segments.1.cross_grade=nan"], ["terrain.segments[1].cross_grade",
                                                        "finite"]),
    (["--set", "terrain.segments.0.cross_grade=2"], ["cross_grade", "[-1, 1]"]),
    (["--set", "heading.controller=steer"], ["heading.controller", "allowed"]),
    (["--set", "heading.lookahead_m=0"], ["heading.lookahead_m", "[0.05, 100]"]),
    (["--set", "heading.max_torque_frac=1.5"], ["heading.max_torque_frac", "(0, 1]"]),
    (["--set", "heading.tilt=1"], ["heading.tilt", "allowed"]),
])
def test_bad_side_slopes_and_heading_loops_are_refused(refused, argv, words):
    """A cross grade beyond the tyres' friction, non-finite or out of range, and a bad
    heading loop each exit 2 with one line naming the field."""
    refused(["run", "rover-sideslope", *argv], *words)


@pytest.mark.parametrize("law", [n for n in controllers.names() if n != "none"])
def test_any_registered_controller_can_be_the_heading_loops_adaptive_term(law):
    """Every registered controller runs as the heading loop's adaptive term on the side slope
    (the rule base with the shipped example file) and, with the loop's PD part and pure
    pursuit around it, keeps the rover within 0.3 m of its line (measured 0.04-0.26 m),
    where no loop drifts 2.9 m."""
    sets = [f"heading.controller={law}"] + [
        f"heading.{law}.{k}={v}" for k, v in required_params(law).items()]
    s = run(scenarios.load("rover-sideslope", sets)).summary
    assert s["heading"]["controller"] == law
    assert s["lateral_drift_m"] <= 0.3


def test_the_heading_difference_comes_first_and_the_speed_torque_gives_way():
    """When the speed loop asks for the full motor torque and the heading loop for a
    difference D, every wheel stays within the motor limit, the difference is applied whole
    (right wheels - left wheels = 2 D) and the speed share is cut to limit - |D|, which the
    plant reports (speed_clipped = +1) for the speed law's anti-windup."""
    plant = RoverPlant(GradeProfile([(20.0, 0.0)]))
    lim, d = plant.torque_limit_nm, 2.0
    plant.step(plant.u_max, d)
    tau = np.array(plant.wheel_torques_nm)
    right, left = tau[plant.wheel_sides > 0], tau[plant.wheel_sides < 0]
    assert np.all(np.abs(tau) <= lim + 1e-12)
    assert np.allclose(right - left, 2.0 * d)
    assert plant.torque_nm == pytest.approx(lim - d)
    assert plant.speed_clipped == 1
    plant.step(0.5 * plant.u_max, d)  # within the limit left: nothing gives way
    assert plant.speed_clipped == 0
