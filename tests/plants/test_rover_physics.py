"""The MuJoCo rover and its terrain: real physics, no mocks, each test a few seconds at most."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from rcsmflc.plants import rover
from rcsmflc.plants.base import PlantFault
from rcsmflc.plants.rover import RoverPlant, roll_pitch_from_quat
from rcsmflc.plants.terrain import GradeProfile, build_arena, build_world, rolling_profile

V_D_MPS = 4.2


def drive(plant: RoverPlant, profile: GradeProfile, x_end_m: float) -> np.ndarray:
    """P-loop + grade feed-forward to ``x_end_m``; returns the logged pose rows."""
    rows = []
    obs = plant.reset(0)
    m = plant.nominal_mass_kg
    for _ in range(int(3 * x_end_m / V_D_MPS / plant.dt_s)):
        if obs.position_m >= x_end_m:
            break
        u = m * 2.0 * (V_D_MPS - obs.y) + m * plant.g * profile.grade_at(obs.position_m)
        obs = plant.step(u)
        rows.append(plant.pose_view.copy())
    return np.asarray(rows)


@pytest.mark.parametrize("kind", ["segments", "heightfield"])
def test_pitch_follows_the_profile_grade(kind):
    """On a constant 10 % stretch the chassis pitch is atan(0.10): tan(pitch) within 0.005."""
    profile = GradeProfile([(8.0, 0.0), (20.0, 0.10)], transition_m=1.0)
    pose = drive(RoverPlant(profile, kind), profile, x_end_m=20.0)
    x = pose[:, 0]
    _, pitch = roll_pitch_from_quat(pose[:, 3:])
    on_slope = x > 8.0 + 0.5 + 0.5  # past the blend, both axles on the slope
    assert on_slope.sum() > 500
    assert np.abs(np.tan(pitch[on_slope]) - 0.10).max() < 0.005
    # and the cheap per-step accessor agrees with the profile at the end
    plant_err = np.tan(pitch[-1]) - profile.grade_at(float(x[-1]))
    assert abs(plant_err) < 0.005


def test_drives_straight_and_upright():
    """Equal torques on a symmetric rover: no roll beyond 0.5 deg, lateral drift < 0.1 m."""
    profile = GradeProfile([(10.0, 0.0), (15.0, 0.10), (15.0, -0.10)], transition_m=2.0)
    pose = drive(RoverPlant(profile), profile, x_end_m=40.0)
    roll, _ = roll_pitch_from_quat(pose[:, 3:])
    assert pose[-1, 0] >= 40.0
    assert np.abs(pose[:, 1]).max() < 0.1
    assert np.degrees(np.abs(roll)).max() < 0.5


def test_torque_never_exceeds_the_motor_limit():
    """A huge commanded force saturates at tau_max per wheel, in ctrl and in the actuator."""
    plant = RoverPlant(GradeProfile([(30.0, 0.0)]))
    lim = plant.torque_limit_nm
    assert plant.u_max == pytest.approx(4 * lim / plant.wheel_radius_m)
    for u in (1e9, -1e9, 1e300):
        plant.reset(0)
        for _ in range(50):
            plant.step(u)
            assert plant.last_saturated
            assert np.abs(plant.data.ctrl).max() <= lim
            assert np.abs(plant.data.actuator_force).max() <= lim + 1e-9
    plant.step(0.5 * plant.u_max)
    assert not plant.last_saturated
    assert plant.torque_nm == pytest.approx(0.5 * lim)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_input_never_reaches_the_motors(bad):
    """A NaN/inf force raises PlantFault before touching data.ctrl; the state stays finite."""
    plant = RoverPlant(GradeProfile([(30.0, 0.0)]))
    for _ in range(10):
        plant.step(50.0)
    ctrl_before = plant.data.ctrl.copy()
    with pytest.raises(PlantFault, match=r"step 11, t = 0\.020 s: input u = .* not finite"):
        plant.step(bad)
    assert np.array_equal(plant.data.ctrl, ctrl_before)
    assert np.isfinite(plant.data.qpos).all() and np.isfinite(plant.data.qvel).all()


def test_flipped_robot_raises_plant_fault():
    """An upside-down chassis (up axis pointing down) is reported as flipped, with step and
    time, at the first state check (the tilt is read every ``_CHECK_EVERY`` steps)."""
    plant = RoverPlant(GradeProfile([(30.0, 0.0)]))
    plant.data.qpos[2] += 1.0                  # lift it clear of the ground
    plant.data.qpos[3:7] = [0.0, 1.0, 0.0, 0.0]  # 180 deg about x
    mujoco.mj_forward(plant.model, plant.data)
    n = rover._CHECK_EVERY
    with pytest.raises(PlantFault, match=rf"step {n}, t = {n * 0.002:.3f} s: robot flipped"):
        for _ in range(n):
            plant.step(0.0)


def test_invalid_state_raises_plant_fault_not_nan():
    """A NaN velocity in the state ends the run with PlantFault naming MuJoCo's warning."""
    plant = RoverPlant(GradeProfile([(30.0, 0.0)]))
    for _ in range(5):
        plant.step(10.0)
    plant.data.qvel[0] = math.nan
    with pytest.raises(PlantFault, match=r"step 6, t = 0\.012 s: .*(qacc|qvel|qpos)"):
        plant.step(10.0)


def test_model_parameters_come_from_the_model():
    """Mass 40 kg (payload excluded from nominal), I_R = 4 x 0.5 m r^2 / r^2 = 3 kg, g 9.81."""
    plant = RoverPlant(GradeProfile([(30.0, 0.0)]), payload_kg=12.5)
    assert plant.nominal_mass_kg == pytest.approx(40.0)
    assert plant.total_mass_kg == pytest.approx(52.5)
    assert plant.reflected_inertia_kg == pytest.approx(3.0)
    assert plant.wheel_radius_m == pytest.approx(0.15)
    assert plant.g == pytest.approx(9.81)
    assert plant.dt_s == pytest.approx(0.002)


def test_height_is_the_integral_of_the_grade():
    """z(x) is C1 and dz/dx equals the blended grade, scalar and vector paths agree."""
    profile = GradeProfile([(10.0, 0.0), (20.0, 0.05), (10.0, 0.10), (20.0, -0.10)],
                           transition_m=4.0)
    x = np.linspace(-5.0, 80.0, 170001)
    assert np.abs(np.gradient(profile.height_at(x), x) - profile.grade_at(x)).max() < 1e-4
    # by hand: ramp 8..12 m to 5 % (0.1 m), 16 m at 5 % (0.8 m), half the next ramp (0.125 m)
    assert profile.height_at(30.0) == pytest.approx(1.025, abs=1e-12)
    assert profile.height_at(0.0) == 0.0
    for xs in (-1.0, 9.0, 10.5, 29.0, 31.9, 55.0, 90.0):
        assert profile.grade_at(xs) == pytest.approx(float(profile.grade_at(np.array([xs]))[0]))
    rolling = rolling_profile(3, 200.0, 0.08)
    assert np.abs(rolling.grade_at(np.linspace(0, 220, 5000))).max() <= 0.08 + 1e-12


@pytest.mark.parametrize(
    ("make", "field"),
    [
        (lambda: GradeProfile([(10.0, 0.0), (0.0, 0.1)]), r"terrain\.segments\[1\]\.length_m"),
        (lambda: GradeProfile([(10.0, math.nan)]), r"terrain\.segments\[0\]\.grade"),
        (lambda: GradeProfile([(10.0, 0.0)], transition_m=-1.0), r"terrain\.transition_m"),
        (lambda: build_world(GradeProfile([(10.0, 0.0)]), payload_kg=-1.0), r"payload_kg"),
        (lambda: build_arena(GradeProfile([(10.0, 0.0)]), kind="lava"),
         r"terrain\.kind = 'lava'.*segments, heightfield"),
        (lambda: RoverPlant(GradeProfile([(10.0, 0.0), (10.0, 0.8)])),
         r"terrain\.segments\[1\]\.grade = 0\.8 needs \d+ N, motors give at most 213 N "
         r"\(\d+ % short\)"),
    ],
)
def test_bad_inputs_raise_value_error_naming_the_field(make, field):
    """Invalid terrain, payload, kind or an unclimbable grade fail fast, naming the field."""
    with pytest.raises(ValueError, match=field):
        make()


def test_steady_climb_force_is_weight_component_plus_rolling_loss():
    """Holding speed on 10 % takes m g sin(atan 0.1) + the wheel-damping loss, within 1 %."""
    profile = GradeProfile([(5.0, 0.10), (40.0, 0.10)])
    plant = RoverPlant(profile)
    obs = plant.reset(0)
    m = plant.nominal_mass_kg
    forces, speeds = [], []
    for k in range(int(8.0 / plant.dt_s)):
        u = m * 5.0 * (V_D_MPS - obs.y) + m * plant.g * 0.10
        obs = plant.step(u)
        if k * plant.dt_s > 6.0:
            forces.append(u)
            speeds.append(obs.y)
    need = m * plant.g * math.sin(math.atan(0.10)) + plant.rolling_loss_n(np.mean(speeds))
    assert np.mean(forces) == pytest.approx(need, rel=0.01)


def test_velocity_noise_is_seeded_and_has_the_requested_std():
    """y = y_true + N(0, sigma): same seed, same noise; sample std within 5 % of sigma."""
    plant = RoverPlant(GradeProfile([(30.0, 0.0)]), velocity_noise_std=0.02)

    def noise(seed):
        plant.reset(seed)
        return np.array([(o.y - o.y_true) for o in (plant.step(20.0) for _ in range(5000))])

    a, b = noise(1), noise(1)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, noise(2))
    assert np.std(a) == pytest.approx(0.02, rel=0.05)
