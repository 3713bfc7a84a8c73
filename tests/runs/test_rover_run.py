"""The rover under the hybrid RC-SMFLC law, on real MuJoCo physics (paper Section 6.2).

The paper cases are shortened for CI (45 m per grade, about 11 s at 4.2 m/s, enough for the
8 s settling window plus the final-error second); the built-in scenarios are 100 m per grade.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from rcsmflc.cli import main
from rcsmflc.control.hybrid import Hybrid
from rcsmflc.runs import scenario as scenarios
from rcsmflc.runs.rover_run import build_hybrid, build_plant
from rcsmflc.runs.runner import run

SHORT = ["terrain.segments.0.length_m=20", "terrain.segments.1.length_m=45",
         "terrain.segments.2.length_m=45"]
#: a rover run that faults: over a sharp 60 % drop at 15 m/s the rover flips (~2300 steps);
#: a physics step far too long (rover.timestep_s=0.2) did this before timesteps were bounded
FLIP = ["--set", "terrain.transition_m=0", "--set", "terrain.segments.1.grade=-0.6",
        "--set", "speed.target_mps=15", "--set", "speed.ramp_s=1"]


def run_json(capsys, name: str, sets: list[str], *extra: str) -> dict:
    args = [a for s in sets for a in ("--set", s)]
    assert main(["run", name, *args, *extra, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def grade_phases(summary: dict) -> list[dict]:
    return [p for p in summary["phases"] if p["grade"] != 0.0]


@pytest.mark.parametrize("name", ["rover-uphill", "rover-downhill"])
def test_speed_settles_within_8s_of_every_grade_change(capsys, name):
    """On each grade of the paper cases the true speed enters and stays in 4.2 +/- 0.05 m/s
    within 8 s of the robot entering the grade, with final |e| <= 0.02 m/s."""
    s = run_json(capsys, name, SHORT)
    assert s["converged"]
    for p in grade_phases(s):
        assert p["settling_time_s"] is not None and p["settling_time_s"] <= 8.0, p
        assert p["final_abs_error"] <= 0.02, p


@pytest.mark.parametrize("name", ["rover-uphill", "rover-downhill"])
@pytest.mark.parametrize("seed", range(5))
def test_speed_settles_with_velocity_noise(capsys, name, seed):
    """With sigma = 0.02 m/s Gaussian noise on the measured speed, every grade of the full
    paper case (100 m, 24 s of it) still settles within 8 s to 4.2 +/- 0.05 m/s (true speed)
    and the final |e| is <= 0.03 m/s, for each of five noise seeds (measured: within 2.9 s,
    final |e| <= 0.014 m/s)."""
    s = run_json(capsys, name, ["noise.velocity_std=0.02"], "--seed", str(seed), "--no-rrd")
    for p in grade_phases(s):
        assert p["settling_time_s"] is not None and p["settling_time_s"] <= 8.0, p
        assert p["final_abs_error"] <= 0.03, p


def test_robot_stays_upright_and_straight(capsys):
    """Driving the paper's uphill case, the chassis never rolls more than 0.05 rad, its pitch
    follows the grade within 0.05 rad, and it drifts sideways less than 0.5 m."""
    s = run_json(capsys, "rover-uphill", SHORT)
    assert s["max_abs_roll_rad"] < 0.05
    assert s["max_abs_pitch_error_rad"] < 0.05
    assert s["lateral_drift_m"] < 0.5


def test_force_never_exceeds_the_motor_limits():
    """With a payload the controller does not know, a steep grade and a 0.5 s speed ramp
    whose feedforward alone asks for more than the motors give, the commanded force
    saturates but stays within the motors' range, and the torque MuJoCo applies at each
    wheel (replaying the run's forces on the same plant) never exceeds tau_max."""
    scn = scenarios.load("rover-uphill", SHORT + ["rover.payload_kg=20", "speed.ramp_s=0.5",
                                                  "terrain.segments.2.grade=0.15"])
    res = run(scn)
    plant = build_plant(scn)
    u = res.trace.u
    assert res.summary["saturated_fraction"] > 0.0  # the limit is actually reached
    assert np.all(np.isfinite(u))
    assert np.max(np.abs(u)) <= plant.u_max + 1e-9
    plant.reset(scn.seed)
    worst = 0.0
    for f in u:
        plant.step(float(f))
        worst = max(worst, float(np.abs(plant.data.actuator_force).max()))
    assert worst <= plant.torque_limit_nm + 1e-9


def test_nan_speed_reading_never_reaches_the_motors():
    """A NaN speed measurement makes the hybrid law hold its last force: the motors receive
    a finite torque and the physics stays valid."""
    scn = scenarios.load("rover-uphill", SHORT)
    plant = build_plant(scn)
    hyb: Hybrid = build_hybrid(scn, plant)
    obs = plant.reset(0)
    for k in range(500):
        y = math.nan if k % 7 == 3 else obs.y
        f = hyb.update(y, min(4.2, 1.4 * k * plant.dt_s), 1.4)
        assert math.isfinite(f)
        obs = plant.step(f)
    assert hyb.held_nonfinite == len([k for k in range(500) if k % 7 == 3])
    assert math.isfinite(obs.y_true)


@pytest.mark.parametrize("override, field", [
    ("terrain.segments.2.grade=0.9", "terrain.segments[2].grade"),
    ("terrain.segments.1.length_m=0", "terrain.segments[1].length_m"),
    ("rover.payload_kg=-3", "rover.payload_kg"),
    ("terrain.kind=lava", "terrain.kind"),
])
def test_impossible_or_bad_terrain_is_a_one_line_exit_2(capsys, override, field):
    """An impossible profile (a grade the motors cannot hold), a non-positive segment, a
    negative mass or an unknown terrain kind exits 2 with one stderr line naming the field."""
    assert main(["run", "rover-uphill", "--set", override, "--json"]) == 2
    out = capsys.readouterr()
    assert out.out == ""
    lines = out.err.strip().splitlines()
    assert len(lines) == 1 and field in lines[0]


def test_infeasible_grade_message_says_by_how_much(capsys):
    """The impossible-grade message states the force needed, the force available and the
    shortfall."""
    main(["run", "rover-uphill", "--set", "terrain.segments.2.grade=0.9"])
    err = capsys.readouterr().err
    assert "needs" in err and "motors give at most" in err and "% short" in err


def test_physics_divergence_exits_1_naming_step_time_and_cause(capsys):
    """A sharp 60 % drop taken at 15 m/s makes the rover flip: the run
    stops with exit 1 and a message naming the step, the time and the cause."""
    assert main(["run", "rover-uphill", *FLIP, "--json"]) == 1
    err = capsys.readouterr().err
    assert "step" in err and "t =" in err and any(c in err for c in ("flipped", "NaN", "forward speed is"))


def test_pose_samples_keep_every_sample_when_the_buffer_outgrows_its_first_size():
    """The run's pose-sample buffer doubles when full (a run longer than it was sized
    for) and hands back every sample in order; a Ctrl-C cut (``n`` lowered) keeps the
    first ``n``."""
    from rcsmflc.runs.rover_run import _Samples

    samples = _Samples((2, 3), 1)
    want = np.arange(10 * 6, dtype=float).reshape(10, 2, 3)
    for row in want:
        samples.add(row)
    np.testing.assert_array_equal(samples.array(), want)
    samples.n = 4
    np.testing.assert_array_equal(samples.array(), want[:4])


def test_flat_phase_before_a_steep_climb_ends_on_the_flat(capsys):
    """A flat phase ends where the next grade starts to blend in: before a 20 % climb, the
    tuned PI's flat phase ends in the band with final |e| below 0.005 m/s, so the run
    converges (measured from the nominal boundary, the blend's first metre slowed the rover
    to 0.058 m/s below v_d at the flat phase's end: converged false, final |e| 0.0074)."""
    s = run_json(capsys, "rover-uphill", SHORT + ["terrain.segments.1.grade=0.2"],
                 "--controller", "pid")
    flat = s["phases"][0]
    assert flat["settling_time_s"] is not None, flat
    assert flat["final_abs_error"] < 0.005, flat
    assert s["converged"]


def test_flat_final_error_with_the_pd_alone_is_its_steady_state_error():
    """With the PD alone (``none``) the rover holds a steady lag on the flat, the rolling
    loss over m_eff Kp (0.0173 m/s); the flat phase's final |e| reads that lag within 2 %,
    for a climb or a descent next (from the nominal boundary it read 14-15 % high before the
    climb and 14 % low before the descent)."""
    for name in ("rover-uphill", "rover-downhill"):
        res = run(scenarios.load(name, SHORT, controller="none"))
        x = res.trace.extra["x_m"]
        e = np.abs(res.trace.y_true - res.trace.y_d)
        flat = res.summary["phases"][0]
        # the lag over a second of the flat well clear of the blend (it ends 3 m before it)
        k = int(np.searchsorted(x, 19.0 - 3.0))
        lag = float(np.mean(e[k - round(1.0 / 0.002):k]))
        assert flat["final_abs_error"] == pytest.approx(lag, rel=0.02), (name, flat, lag)
